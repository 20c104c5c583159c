// Materials and textures in the scene data (bind group 1): what closest-hit shaders read, and what
// TRACE itself reads to alpha-test hits. Part of every module that traces (wavefront, megakernel and
// ray queries). Mirrors the records written by src/trace/gpu_scene.cpp.

// glTF 2.0 metallic-roughness with the KHR_materials_* extensions, as include/rtwave/scene.h's
// Material (which documents each field); the textures are read by slot with rtMaterialTexture.
struct RtMaterial {
  baseColorFactor: vec4f,
  emissive: vec3f,
  baseColorTexture: i32,         // -1: none
  twoSided: bool,
  alphaMode: u32,                // 0 opaque, 1 mask, 2 blend
  alphaCutoff: f32,
  metallic: f32,
  roughness: f32,                // perceptual: GGX alpha = roughness^2
  metallicRoughnessTexture: i32, // G scales roughness, B metallic
  emissiveTexture: i32,
  specular: f32,                 // KHR_materials_specular's factor (0: no dielectric layer)
  normalTexture: i32,            // tangent-space normal map, -1: none
  normalScale: f32,
  unlit: bool,
  ior: f32,
  specularColor: vec3f,
  transmission: f32,
  thickness: f32,                // > 0: the mesh bounds a medium; 0: thin-walled
  attenuation: vec3f,            // the medium's Beer-Lambert coefficient per unit length
  dispersion: f32,               // 20 / Abbe number
  diffuseTransmission: f32,
  diffuseTransmissionColor: vec3f,
  clearcoat: f32,
  clearcoatRoughness: f32,
  clearcoatNormalScale: f32,
  sheenColor: vec3f,
  sheenRoughness: f32,
  iridescence: f32,
  iridescenceIor: f32,
  iridescenceThicknessMin: f32,  // nm
  iridescenceThicknessMax: f32,
  anisotropyStrength: f32,
  anisotropyRotation: f32,       // radians, from the tangent towards the bitangent
}

fn rtWordF(word: u32) -> f32 {
  return bitcast<f32>(rtSceneData[word]);
}

fn rtWordVec3(word: u32) -> vec3f {
  return vec3f(rtWordF(word), rtWordF(word + 1u), rtWordF(word + 2u));
}

// The vertices (indices into the vertex arrays) of triangle `primitive` of the mesh whose record
// starts at word `meshRecord`.
fn rtTriangleVertices(meshRecord: u32, primitive: u32) -> vec3u {
  let k = rtScene.indexWord + rtSceneData[meshRecord] + 3u * primitive;
  return vec3u(rtSceneData[k], rtSceneData[k + 1u], rtSceneData[k + 2u]) + vec3u(rtSceneData[meshRecord + 1u]);
}

// A mesh record's attributes word (kMeshHas* in gpu_scene.h): a mesh stores only the vertex
// attributes it has, each section indexed from the mesh's own first element.
const RT_MESH_HAS_COLORS: u32 = 1u;
const RT_MESH_HAS_TANGENTS: u32 = 2u;
const RT_MESH_HAS_NORMALS: u32 = 4u;
const RT_MESH_HAS_UVS: u32 = 8u;

fn rtMeshHas(meshRecord: u32, which: u32) -> bool {
  return (rtSceneData[meshRecord + 7u] & which) != 0u;
}

// The element of `vertex` (as rtTriangleVertices gives it) in the section whose first element for
// this mesh is at word `firstSlot` of its record.
fn rtMeshElement(meshRecord: u32, firstSlot: u32, vertex: u32) -> u32 {
  return rtSceneData[meshRecord + firstSlot] + (vertex - rtSceneData[meshRecord + 1u]);
}

fn rtVertexNormal(meshRecord: u32, vertex: u32) -> vec3f {
  return rtWordVec3(rtScene.normalWord + 3u * rtMeshElement(meshRecord, 2u, vertex));
}

fn rtVertexUv(meshRecord: u32, vertex: u32) -> vec2f {
  let w = rtScene.uvWord + 2u * rtMeshElement(meshRecord, 3u, vertex);
  return vec2f(rtWordF(w), rtWordF(w + 1u));
}

fn rtVertexColor(meshRecord: u32, vertex: u32) -> vec4f {
  let w = rtScene.colorWord + 4u * rtMeshElement(meshRecord, 8u, vertex);
  return vec4f(rtWordF(w), rtWordF(w + 1u), rtWordF(w + 2u), rtWordF(w + 3u));
}

fn rtVertexTangent(meshRecord: u32, vertex: u32) -> vec4f {
  let w = rtScene.tangentWord + 4u * rtMeshElement(meshRecord, 9u, vertex);
  return vec4f(rtWordF(w), rtWordF(w + 1u), rtWordF(w + 2u), rtWordF(w + 3u));
}

// The first word of material `id`'s record (packMaterial in src/trace/gpu_scene.cpp): factors, then
// 8 words per texture slot from RT_MATERIAL_SLOT_WORD.
fn rtMaterialWord(id: u32) -> u32 {
  return rtScene.materialWord + min(id, rtScene.materialCount - 1u) * RT_MATERIAL_WORDS;
}

const RT_MATERIAL_SLOT_WORD: u32 = 48u;

fn rtSlotTexture(w: u32, slot: u32) -> i32 {
  return bitcast<i32>(rtSceneData[w + RT_MATERIAL_SLOT_WORD + 8u * slot]);
}

fn rtMaterial(id: u32) -> RtMaterial {
  let w = rtMaterialWord(id);
  let flags = rtSceneData[w + 7u];
  var m: RtMaterial;
  m.baseColorFactor = vec4f(rtWordF(w), rtWordF(w + 1u), rtWordF(w + 2u), rtWordF(w + 3u));
  m.emissive = rtWordVec3(w + 4u);
  m.twoSided = (flags & 1u) != 0u;
  m.alphaMode = (flags >> 1u) & 3u;
  m.unlit = (flags & 8u) != 0u;
  m.alphaCutoff = rtWordF(w + 8u);
  m.metallic = rtWordF(w + 9u);
  m.roughness = rtWordF(w + 10u);
  m.normalScale = rtWordF(w + 11u);
  m.ior = rtWordF(w + 12u);
  m.specular = rtWordF(w + 13u);
  m.specularColor = rtWordVec3(w + 14u);
  m.transmission = rtWordF(w + 17u);
  m.thickness = rtWordF(w + 18u);
  m.attenuation = rtWordVec3(w + 19u);
  m.dispersion = rtWordF(w + 22u);
  m.diffuseTransmission = rtWordF(w + 23u);
  m.diffuseTransmissionColor = rtWordVec3(w + 24u);
  m.clearcoat = rtWordF(w + 27u);
  m.clearcoatRoughness = rtWordF(w + 28u);
  m.clearcoatNormalScale = rtWordF(w + 29u);
  m.sheenColor = rtWordVec3(w + 30u);
  m.sheenRoughness = rtWordF(w + 33u);
  m.iridescence = rtWordF(w + 34u);
  m.iridescenceIor = rtWordF(w + 35u);
  m.iridescenceThicknessMin = rtWordF(w + 36u);
  m.iridescenceThicknessMax = rtWordF(w + 37u);
  m.anisotropyStrength = rtWordF(w + 38u);
  m.anisotropyRotation = rtWordF(w + 39u);
  m.baseColorTexture = rtSlotTexture(w, RT_BASE_COLOR_TEXTURE);
  m.metallicRoughnessTexture = rtSlotTexture(w, RT_METALLIC_ROUGHNESS_TEXTURE);
  m.emissiveTexture = rtSlotTexture(w, RT_EMISSIVE_TEXTURE);
  m.normalTexture = rtSlotTexture(w, RT_NORMAL_TEXTURE);
  return m;
}

fn rtSrgbToLinear(c: vec3f) -> vec3f {
  return select(pow((c + 0.055) / 1.055, vec3f(2.4)), c / 12.92, c <= vec3f(0.04045));
}

fn rtTexel(texelWord: u32, width: u32, x: u32, y: u32) -> vec4f {
  return unpack4x8unorm(rtSceneData[rtScene.texelWord + texelWord + y * width + x]);
}

// Bilinear sample of mip level `level` (clamped) of texture `texture`, repeating; sRGB textures are
// decoded to linear. Returns white for a missing texture.
fn rtSampleTexture(texture: i32, uv: vec2f, level: u32) -> vec4f {
  if (texture < 0 || u32(texture) >= rtScene.textureCount) {
    return vec4f(1.0);
  }
  let rec = rtScene.textureWord + u32(texture) * RT_TEXTURE_WORDS;
  let mips = rtSceneData[rec + 2u];
  if (mips == 0u) {
    return vec4f(1.0);
  }
  let mip = min(level, mips - 1u);
  let width = max(rtSceneData[rec] >> mip, 1u);
  let height = max(rtSceneData[rec + 1u] >> mip, 1u);
  let texels = rtSceneData[rec + 4u + mip];
  let p = fract(uv) * vec2f(f32(width), f32(height)) - 0.5;
  let f = fract(p);
  let x0 = (i32(floor(p.x)) + i32(width)) % i32(width);
  let y0 = (i32(floor(p.y)) + i32(height)) % i32(height);
  let x1 = (x0 + 1) % i32(width);
  let y1 = (y0 + 1) % i32(height);
  let a = mix(rtTexel(texels, width, u32(x0), u32(y0)), rtTexel(texels, width, u32(x1), u32(y0)), f.x);
  let b = mix(rtTexel(texels, width, u32(x0), u32(y1)), rtTexel(texels, width, u32(x1), u32(y1)), f.x);
  var c = mix(a, b, f.y);
  if (rtSceneData[rec + 3u] != 0u) {
    c = vec4f(rtSrgbToLinear(c.rgb), c.a);
  }
  return c;
}


// The textures of a material, by slot (TextureSlot in include/rtwave/scene.h): each sampled at its
// own KHR_texture_transform of the UV. The channels each uses are Material's.
const RT_BASE_COLOR_TEXTURE: u32 = 0u;
const RT_METALLIC_ROUGHNESS_TEXTURE: u32 = 1u;
const RT_EMISSIVE_TEXTURE: u32 = 2u;
const RT_NORMAL_TEXTURE: u32 = 3u;
const RT_SPECULAR_TEXTURE: u32 = 4u;
const RT_SPECULAR_COLOR_TEXTURE: u32 = 5u;
const RT_TRANSMISSION_TEXTURE: u32 = 6u;
const RT_THICKNESS_TEXTURE: u32 = 7u;
const RT_CLEARCOAT_TEXTURE: u32 = 8u;
const RT_CLEARCOAT_ROUGHNESS_TEXTURE: u32 = 9u;
const RT_CLEARCOAT_NORMAL_TEXTURE: u32 = 10u;
const RT_SHEEN_COLOR_TEXTURE: u32 = 11u;
const RT_SHEEN_ROUGHNESS_TEXTURE: u32 = 12u;
const RT_DIFFUSE_TRANSMISSION_TEXTURE: u32 = 13u;
const RT_DIFFUSE_TRANSMISSION_COLOR_TEXTURE: u32 = 14u;
const RT_IRIDESCENCE_TEXTURE: u32 = 15u;
const RT_IRIDESCENCE_THICKNESS_TEXTURE: u32 = 16u;
const RT_ANISOTROPY_TEXTURE: u32 = 17u;
const RT_TEXTURE_SLOTS: u32 = 18u;

fn rtTransformUv(materialWord: u32, slot: u32, uv: vec2f) -> vec2f {
  let t = materialWord + RT_MATERIAL_SLOT_WORD + 8u * slot + 1u;
  return vec2f(rtWordF(t) * uv.x + rtWordF(t + 1u) * uv.y + rtWordF(t + 2u),
               rtWordF(t + 3u) * uv.x + rtWordF(t + 4u) * uv.y + rtWordF(t + 5u));
}

// Whether material `id` has a texture in `slot`.
fn rtMaterialHasTexture(id: u32, slot: u32) -> bool {
  return slot < RT_TEXTURE_SLOTS && rtSlotTexture(rtMaterialWord(id), slot) >= 0;
}

// Texture `slot` of material `id` at `uv` (mip 0): white when the material has none.
fn rtMaterialTexture(id: u32, slot: u32, uv: vec2f) -> vec4f {
  if (slot >= RT_TEXTURE_SLOTS) {
    return vec4f(1.0);
  }
  let w = rtMaterialWord(id);
  return rtSampleTexture(rtSlotTexture(w, slot), rtTransformUv(w, slot, uv), 0u);
}

// The textures of material `id` at `uv` in the slots whose bits `slots` sets (bit k: slot k), white
// where it has none or the bit is clear: one loop, so that a shader reading many slots carries one
// copy of the sampler (lavapipe compiles it in a fraction of the time 18 inlined copies take).
fn rtMaterialTextures(id: u32, uv: vec2f, slots: u32) -> array<vec4f, RT_TEXTURE_SLOTS> {
  let w = rtMaterialWord(id);
  var texels: array<vec4f, RT_TEXTURE_SLOTS>;
  for (var slot = 0u; slot < RT_TEXTURE_SLOTS; slot++) {
    texels[slot] = vec4f(1.0);
    let texture = rtSlotTexture(w, slot);
    if (texture >= 0 && (slots & (1u << slot)) != 0u) {
      texels[slot] = rtSampleTexture(texture, rtTransformUv(w, slot, uv), 0u);
    }
  }
  return texels;
}

// ---- alpha testing, inside the traversal (include/rtwave/accel/alpha_coverage.h states the rule) ----

const RT_INSTANCE_ALPHA_TESTED: u32 = 256u;  // kInstanceAlphaTested, in the instance's mask word

// An integer hash (lowbias32, Chris Wellons): for alpha thresholds, and random numbers in programs.
fn rtHash(x: u32) -> u32 {
  var h = x;
  h ^= h >> 16u;
  h *= 0x7FEB352Du;
  h ^= h >> 15u;
  h *= 0x846CA68Bu;
  h ^= h >> 16u;
  return h;
}

// BLEND's threshold in [0, 1): a hash of the ray, the instance and the triangle (alphaThreshold).
fn rtAlphaThreshold(ray: RtRayDesc, instance: u32, primitive: u32) -> f32 {
  var h = rtHash((instance * 0x9E3779B9u) ^ primitive);
  h = rtHash(h ^ bitcast<u32>(ray.origin.x));
  h = rtHash(h ^ bitcast<u32>(ray.origin.y));
  h = rtHash(h ^ bitcast<u32>(ray.origin.z));
  h = rtHash(h ^ bitcast<u32>(ray.direction.x));
  h = rtHash(h ^ bitcast<u32>(ray.direction.y));
  h = rtHash(h ^ bitcast<u32>(ray.direction.z));
  return f32(h >> 8u) / 16777216.0;
}

// Whether a hit at barycentrics (b1, b2) on `primitive` of `mesh` counts: always for opaque materials;
// for MASK when the coverage reaches the cutoff; for BLEND when it exceeds rtAlphaThreshold.
fn rtAlphaAccepts(ray: RtRayDesc, instance: u32, mesh: u32, primitive: u32, b1: f32, b2: f32) -> bool {
  let m = rtScene.meshWord + mesh * RT_MESH_WORDS;
  let material = rtSceneData[rtScene.triangleMaterialWord + rtSceneData[m + 4u] + primitive];
  let w = rtMaterialWord(material);
  let mode = (rtSceneData[w + 7u] >> 1u) & 3u;
  if (mode == 0u) {
    return true;
  }
  let i = rtTriangleVertices(m, primitive);
  let b0 = 1.0 - b1 - b2;
  var uv = vec2f(b1, b2);
  if (rtMeshHas(m, RT_MESH_HAS_UVS)) {
    uv = b0 * rtVertexUv(m, i.x) + b1 * rtVertexUv(m, i.y) + b2 * rtVertexUv(m, i.z);
  }
  var alpha = rtWordF(w + 3u) * rtSampleTexture(rtSlotTexture(w, RT_BASE_COLOR_TEXTURE),
                                                rtTransformUv(w, RT_BASE_COLOR_TEXTURE, uv), 0u).a;
  if (rtMeshHas(m, RT_MESH_HAS_COLORS)) {
    alpha *= b0 * rtVertexColor(m, i.x).a + b1 * rtVertexColor(m, i.y).a + b2 * rtVertexColor(m, i.z).a;
  }
  if (mode == 1u) {
    return alpha >= rtWordF(w + 8u);
  }
  return alpha > rtAlphaThreshold(ray, instance, primitive);
}
