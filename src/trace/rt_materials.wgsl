// Materials and textures in the scene data (bind group 1): what closest-hit shaders read, and what
// TRACE itself reads to alpha-test hits. Part of every module that traces (wavefront, megakernel and
// ray queries). Mirrors the records written by src/trace/gpu_scene.cpp.

// glTF 2.0 metallic-roughness, as include/rtwave/scene.h's Material.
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
  specular: f32,                 // weight of the dielectric specular layer
  normalTexture: i32,            // tangent-space normal map, -1: none
  normalScale: f32,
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

fn rtVertexUv(vertex: u32) -> vec2f {
  return vec2f(rtWordF(rtScene.uvWord + 2u * vertex), rtWordF(rtScene.uvWord + 2u * vertex + 1u));
}

fn rtMaterial(id: u32) -> RtMaterial {
  let w = rtScene.materialWord + min(id, rtScene.materialCount - 1u) * RT_MATERIAL_WORDS;
  let flags = rtSceneData[w + 8u];
  return RtMaterial(vec4f(rtWordF(w), rtWordF(w + 1u), rtWordF(w + 2u), rtWordF(w + 3u)), rtWordVec3(w + 4u),
                    bitcast<i32>(rtSceneData[w + 7u]), (flags & 1u) != 0u, flags >> 1u, rtWordF(w + 9u),
                    rtWordF(w + 10u), rtWordF(w + 11u), bitcast<i32>(rtSceneData[w + 12u]),
                    bitcast<i32>(rtSceneData[w + 13u]), rtWordF(w + 14u), bitcast<i32>(rtSceneData[w + 15u]),
                    rtWordF(w + 16u));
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


// The textures of a material, by slot: each sampled at its own KHR_texture_transform of the UV.
const RT_BASE_COLOR_TEXTURE: u32 = 0u;
const RT_METALLIC_ROUGHNESS_TEXTURE: u32 = 1u;
const RT_EMISSIVE_TEXTURE: u32 = 2u;
const RT_NORMAL_TEXTURE: u32 = 3u;

fn rtTransformUv(materialWord: u32, slot: u32, uv: vec2f) -> vec2f {
  let t = materialWord + 20u + 6u * slot;
  return vec2f(rtWordF(t) * uv.x + rtWordF(t + 1u) * uv.y + rtWordF(t + 2u),
               rtWordF(t + 3u) * uv.x + rtWordF(t + 4u) * uv.y + rtWordF(t + 5u));
}

// Texture `slot` of material `id` at `uv` (mip 0): white when the material has none.
fn rtMaterialTexture(id: u32, slot: u32, uv: vec2f) -> vec4f {
  let w = rtScene.materialWord + min(id, rtScene.materialCount - 1u) * RT_MATERIAL_WORDS;
  let words = vec4u(7u, 12u, 13u, 15u);  // the texture index of each slot in the record
  let texture = bitcast<i32>(rtSceneData[w + words[min(slot, 3u)]]);
  return rtSampleTexture(texture, rtTransformUv(w, slot, uv), 0u);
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
  let w = rtScene.materialWord + min(material, rtScene.materialCount - 1u) * RT_MATERIAL_WORDS;
  let mode = rtSceneData[w + 8u] >> 1u;
  if (mode == 0u) {
    return true;
  }
  let i = rtTriangleVertices(m, primitive);
  let b0 = 1.0 - b1 - b2;
  var uv = vec2f(b1, b2);
  if (rtSceneData[m + 3u] != 0u) {
    uv = b0 * rtVertexUv(i.x) + b1 * rtVertexUv(i.y) + b2 * rtVertexUv(i.z);
  }
  var alpha = rtWordF(w + 3u) * rtSampleTexture(bitcast<i32>(rtSceneData[w + 7u]), rtTransformUv(w, 0u, uv), 0u).a;
  if (rtSceneData[m + 7u] != 0u) {
    let c = rtScene.colorWord + 3u;
    alpha *= b0 * rtWordF(c + 4u * i.x) + b1 * rtWordF(c + 4u * i.y) + b2 * rtWordF(c + 4u * i.z);
  }
  if (mode == 1u) {
    return alpha >= rtWordF(w + 9u);
  }
  return alpha > rtAlphaThreshold(ray, instance, primitive);
}
