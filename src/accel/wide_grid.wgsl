// The 8-bit child grids of wide nodes (makeWideNode in wide_node.cpp, bvh_layout.h), shared by the
// GPU TLAS build (tlas_build.wgsl) and the BLAS refit (blas_refit.wgsl); prepended to each.

// Infinity or NaN, from the bits: compilers may assume floats are never NaN and fold a comparison.
fn notFinite(x: f32) -> bool { return (bitcast<u32>(x) & 0x7F800000u) == 0x7F800000u; }

// padBounds in math.h.
fn padLow(x: f32) -> f32 { return x - max(abs(x) * 0x1p-20f, 0x1p-100f); }
fn padHigh(x: f32) -> f32 { return x + max(abs(x) * 0x1p-20f, 0x1p-100f); }

fn packBytes(b: vec4u) -> u32 { return b.x | (b.y << 8u) | (b.z << 16u) | (b.w << 24u); }

struct GridAxis {
  origin: f32,
  step: f32,
  e: i32,
  f: i32,  // step = (4 + f) * 2^(e - 2)
}

fn powerOfTwo(e: i32) -> f32 { return ldexp(1.0, e); }

// gridOf in wide_node.cpp: only exact operations decide the grid.
fn gridOf(lo: f32, hi: f32) -> GridAxis {
  var e = -100;
  let extent = hi - lo;
  if (extent > 0.0 && !notFinite(extent)) {
    e = max(e, frexp(extent).exp - 1 - 8);
  }
  loop {
    let unit = powerOfTwo(e - 2);
    let scaled = lo * powerOfTwo(2 - e);
    var k = floor(scaled);
    if (abs(scaled) < 1.0) {
      k = select(0.0, -1.0, lo < 0.0);
    }
    // A zero origin as +0 from the bits: a driver free to ignore the sign of zero (lavapipe is) may
    // make -0 of 0 * unit.
    let origin = select(k * unit, 0.0, (bitcast<u32>(k * unit) & 0x7FFFFFFFu) == 0u);
    for (var f = 0; f < 4; f++) {
      let units = f32(4 + f);
      let step = units * unit;
      if (e >= 126 || (abs(k) + 255.0 * units < 16777216.0 && origin + 255.0 * step >= hi)) {
        return GridAxis(origin, step, e, f);
      }
    }
    e++;
  }
  return GridAxis(0.0, 0.0, 0, 0);  // not reached
}

// A wide node's grid over the children in `present` (bit c: slot c), its origin and rows 1 and 2 but
// the last word (row2.w is 0): qlo/qhi bytes (absent slots inverted, 255 .. 0), exponents and fractions.
struct WideFit {
  origin: vec3f,
  row1: vec4u,
  row2: vec4u,
}

fn fitWideGrid(los: array<vec3f, 4>, his: array<vec3f, 4>, present: u32) -> WideFit {
  var allLo = vec3f(0.0);
  var allHi = vec3f(0.0);
  var seen = false;
  for (var c = 0u; c < 4u; c++) {
    if ((present & (1u << c)) == 0u) {
      continue;
    }
    allLo = select(los[c], min(allLo, los[c]), seen);
    allHi = select(his[c], max(allHi, his[c]), seen);
    seen = true;
  }
  var origin: vec3f;
  var exponents = vec4u(0u);
  var qlo: array<vec4u, 3>;
  var qhi: array<vec4u, 3>;
  for (var a = 0u; a < 3u; a++) {
    let grid = gridOf(allLo[a], allHi[a]);
    origin[a] = grid.origin;
    exponents[a] = u32(grid.e + 127);
    exponents.w |= u32(grid.f) << (2u * a);  // the fractions byte
    let step = grid.step;
    for (var c = 0u; c < 4u; c++) {
      if ((present & (1u << c)) == 0u) {
        qlo[a][c] = 255u;
        qhi[a][c] = 0u;
        continue;
      }
      // Outwards: the highest plane at or below lo, the lowest at or above hi (found from an
      // estimate by the exact decode, so rounding in the estimate cannot change them). The estimate
      // is off by at most one step (the quotient's rounding is far below one step for q <= 255), so
      // one correction each way is the CPU twin's loops (makeWideNode) without the loops.
      let lo = los[c][a];
      let hi = his[c][a];
      var ql = i32(clamp(floor((lo - grid.origin) / step), 0.0, 255.0));
      ql -= select(0, 1, ql > 0 && grid.origin + f32(ql) * step > lo);
      ql += select(0, 1, ql < 255 && grid.origin + f32(ql + 1) * step <= lo);
      var qh = i32(clamp(ceil((hi - grid.origin) / step), 0.0, 255.0));
      qh += select(0, 1, qh < 255 && grid.origin + f32(qh) * step < hi);
      qh -= select(0, 1, qh > 0 && grid.origin + f32(qh - 1) * step >= hi);
      qlo[a][c] = u32(ql);
      qhi[a][c] = u32(qh);
    }
  }
  return WideFit(origin, vec4u(packBytes(qlo[0]), packBytes(qlo[1]), packBytes(qlo[2]), packBytes(qhi[0])),
                 vec4u(packBytes(qhi[1]), packBytes(qhi[2]), packBytes(exponents), 0u));
}
