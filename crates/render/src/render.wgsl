// Instanced primitives of a talus frame. All geometry is built in view space (right-handed,
// camera looking down -z); colours are linear and the target is sRGB, so blending is linear.

struct Globals {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    inv_proj: mat4x4<f32>,
    // Pixel footprint in world units at view depth s: px.x + px.y * s.
    px: vec2<f32>,
    // 1 for orthographic views (2D, cut-away), 0 for perspective.
    ortho: f32,
    // Reach of the ambient occlusion, world units.
    occlusion_radius: f32,
}

@group(0) @binding(0) var<uniform> g: Globals;

// Off-screen clip position: a primitive made only of it is dropped by clipping.
const DROPPED = vec4<f32>(2.0, 2.0, 2.0, 1.0);

fn px_at(depth: f32) -> f32 {
    return g.px.x + g.px.y * depth;
}

// Corners of a unit quad drawn as a 4-vertex triangle strip.
fn corner(i: u32) -> vec2<f32> {
    return vec2<f32>(f32(i & 1u) * 2.0 - 1.0, f32(i >> 1u) * 2.0 - 1.0);
}

struct GrainIn {
    @location(0) center: vec3<f32>,
    @location(1) radius: f32,
    @location(2) color: vec4<f32>,
}

// ---- 2D discs --------------------------------------------------------------------------------

struct DiscOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) offset: vec2<f32>,
    @location(1) @interpolate(flat, either) radius: f32,
    @location(2) @interpolate(flat, either) px: f32,
    @location(3) @interpolate(flat, either) color: vec4<f32>,
}

@vertex
fn disc_vs(@builtin(vertex_index) vi: u32, grain: GrainIn) -> DiscOut {
    let c = (g.view * vec4<f32>(grain.center, 1.0)).xyz;
    let px = px_at(-c.z);
    // One pixel of margin leaves room for the anti-aliased edge.
    let offset = corner(vi) * (grain.radius + px);
    var out: DiscOut;
    out.pos = g.proj * vec4<f32>(c + vec3<f32>(offset, 0.0), 1.0);
    out.offset = offset;
    out.radius = grain.radius;
    out.px = px;
    out.color = grain.color;
    return out;
}

@fragment
fn disc_fs(in: DiscOut) -> @location(0) vec4<f32> {
    let d = length(in.offset);
    // Pixel coverage of the disc edge, a one-pixel linear ramp.
    let coverage = clamp((in.radius - d) / in.px + 0.5, 0.0, 1.0);
    if coverage <= 0.0 {
        discard;
    }
    // Darker towards the rim so that touching grains of one colour stay distinct.
    let rim = min(d / in.radius, 1.0);
    let shade = 1.0 - 0.3 * rim * rim * rim * rim;
    return vec4<f32>(in.color.rgb * shade, in.color.a * coverage);
}

// ---- 3D sphere impostors ---------------------------------------------------------------------

struct SphereOut {
    @builtin(position) pos: vec4<f32>,
    // View-space point on the impostor quad; the eye ray passes through it.
    @location(0) q: vec3<f32>,
    @location(1) @interpolate(flat, either) center: vec3<f32>,
    @location(2) @interpolate(flat, either) radius: f32,
    @location(3) @interpolate(flat, either) color: vec4<f32>,
}

@vertex
fn sphere_vs(@builtin(vertex_index) vi: u32, grain: GrainIn) -> SphereOut {
    let c = (g.view * vec4<f32>(grain.center, 1.0)).xyz;
    let r = grain.radius;
    let margin = px_at(-c.z);
    var u = vec3<f32>(1.0, 0.0, 0.0);
    var v = vec3<f32>(0.0, 1.0, 0.0);
    var s = r + margin;
    var out: SphereOut;
    if g.ortho < 0.5 {
        let d = length(c);
        if d <= r * 1.001 {
            // The eye is inside the sphere: nothing sensible to draw.
            out.pos = DROPPED;
            return out;
        }
        // Quad perpendicular to the eye ray, just covering the silhouette cone of half-angle
        // asin(r/d): half size d tan(asin(r/d)) = r d / sqrt(d^2 - r^2).
        let dir = c / d;
        let helper = select(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(1.0, 0.0, 0.0), abs(dir.y) > 0.99);
        u = normalize(cross(helper, dir));
        v = cross(dir, u);
        s = r * d / sqrt(d * d - r * r) + margin;
    }
    let k = corner(vi);
    let q = c + (k.x * u + k.y * v) * s;
    out.pos = g.proj * vec4<f32>(q, 1.0);
    out.q = q;
    out.center = c;
    out.radius = r;
    out.color = grain.color;
    return out;
}

struct SphereFrag {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn sphere_fs(in: SphereOut) -> SphereFrag {
    let c = in.center;
    let r = in.radius;
    // Eye ray: parallel to -z through the quad point (orthographic), or from the eye.
    var o = vec3<f32>(in.q.xy, c.z);
    var dir = vec3<f32>(0.0, 0.0, -1.0);
    if g.ortho < 0.5 {
        o = vec3<f32>(0.0);
        dir = normalize(in.q);
    }
    let oc = c - o;
    // Distance from the ray to the centre; the cross product avoids cancellation when d >> r.
    let h = length(cross(oc, dir));
    let coverage = clamp((r - h) / px_at(-c.z) + 0.5, 0.0, 1.0);
    if coverage <= 0.0 {
        discard;
    }
    // First hit t = b - sqrt(r^2 - h^2), b = oc·dir; clamped onto the silhouette at the edge.
    let t = dot(oc, dir) - sqrt(max(r * r - h * h, 0.0));
    let hit = o + t * dir;
    let n = (hit - c) / r;
    let light = normalize(vec3<f32>(-0.4, 0.6, 0.7));
    let diffuse = max(dot(n, light), 0.0);
    // Phong highlight of exponent 32 by repeated squaring: pow() is slow on CPU drivers.
    let s1 = max(dot(reflect(-light, n), -dir), 0.0);
    let s2 = s1 * s1;
    let s4 = s2 * s2;
    let s8 = s4 * s4;
    let s16 = s8 * s8;
    let specular = s16 * s16;
    let rgb = in.color.rgb * (0.3 + 0.7 * diffuse) + vec3<f32>(0.2 * specular);
    // Only the z and w rows of the projection matter for the depth.
    let z = g.proj[2].z * hit.z + g.proj[3].z;
    let w = g.proj[2].w * hit.z + g.proj[3].w;
    var out: SphereFrag;
    out.color = vec4<f32>(rgb, in.color.a * coverage);
    out.depth = z / w;
    return out;
}

// ---- segments ----------------------------------------------------------------------------------

struct SegmentIn {
    @location(0) a: vec3<f32>,
    @location(1) b: vec3<f32>,
    @location(2) width: f32,
    @location(3) color: vec4<f32>,
}

struct SegmentOut {
    @builtin(position) pos: vec4<f32>,
    // Signed distance across the band, world units.
    @location(0) across: f32,
    @location(1) half_width: f32,
    @location(2) px: f32,
    @location(3) @interpolate(flat, either) color: vec4<f32>,
}

@vertex
fn segment_vs(@builtin(vertex_index) vi: u32, seg: SegmentIn) -> SegmentOut {
    let a = (g.view * vec4<f32>(seg.a, 1.0)).xyz;
    let b = (g.view * vec4<f32>(seg.b, 1.0)).xyz;
    let k = corner(vi);
    let p = select(a, b, k.x > 0.0);
    var look = vec3<f32>(0.0, 0.0, -1.0);
    if g.ortho < 0.5 {
        look = normalize(p);
    }
    // The band faces the camera: its width direction is normal to the segment and the eye ray.
    let side = cross(b - a, look);
    let len = length(side);
    var out: SegmentOut;
    if len <= 1e-20 {
        out.pos = DROPPED;
        return out;
    }
    let px = px_at(-p.z);
    // Sub-pixel bands are drawn one pixel wide and faded by their true width instead.
    let half_width = max(0.5 * seg.width, 0.5 * px);
    let extent = half_width + px;
    out.pos = g.proj * vec4<f32>(p + side / len * (k.y * extent), 1.0);
    out.across = k.y * extent;
    out.half_width = half_width;
    out.px = px;
    out.color = vec4<f32>(seg.color.rgb, seg.color.a * min(seg.width / px, 1.0));
    return out;
}

@fragment
fn segment_fs(in: SegmentOut) -> @location(0) vec4<f32> {
    let coverage = clamp((in.half_width - abs(in.across)) / in.px + 0.5, 0.0, 1.0);
    if coverage <= 0.0 {
        discard;
    }
    return vec4<f32>(in.color.rgb, in.color.a * coverage);
}

// ---- triangles ---------------------------------------------------------------------------------

struct TriangleIn {
    @location(0) p0: vec3<f32>,
    @location(1) p1: vec3<f32>,
    @location(2) p2: vec3<f32>,
    @location(3) color: vec4<f32>,
}

struct TriangleOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) view_pos: vec3<f32>,
    @location(1) @interpolate(flat, either) color: vec4<f32>,
}

@vertex
fn triangle_vs(@builtin(vertex_index) vi: u32, tri: TriangleIn) -> TriangleOut {
    var p = tri.p0;
    if vi == 1u {
        p = tri.p1;
    } else if vi == 2u {
        p = tri.p2;
    }
    let q = (g.view * vec4<f32>(p, 1.0)).xyz;
    var out: TriangleOut;
    out.pos = g.proj * vec4<f32>(q, 1.0);
    out.view_pos = q;
    out.color = tri.color;
    return out;
}

@fragment
fn triangle_fs(in: TriangleOut) -> @location(0) vec4<f32> {
    // Flat, two-sided shading from the screen-space derivatives: walls read as surfaces.
    let n = normalize(cross(dpdx(in.view_pos), dpdy(in.view_pos)));
    var look = vec3<f32>(0.0, 0.0, 1.0);
    if g.ortho < 0.5 {
        look = normalize(-in.view_pos);
    }
    let shade = 0.6 + 0.4 * abs(dot(n, look));
    return vec4<f32>(in.color.rgb * shade, in.color.a);
}

// ---- ambient occlusion (3D) --------------------------------------------------------------------

// The depth buffer, bound as an unfilterable float texture rather than `texture_depth_2d`:
// WebGPU allows either for Depth32Float, and GLSL (wgpu's GL backend) can load only this one.
@group(1) @binding(0) var depth: texture_2d<f32>;

// Samples of the occlusion's disc around each pixel.
const OCCLUSION_SAMPLES = 16u;

@vertex
fn occlusion_vs(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
    // One triangle covering the whole image.
    let uv = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// The clip-space point of pixel p at its depth in the depth buffer, and that depth.
fn clip_at(p: vec2<i32>) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(depth));
    let q = clamp(p, vec2<i32>(0), size - 1);
    let d = textureLoad(depth, q, 0).r;
    return vec4<f32>(
        (f32(q.x) + 0.5) / f32(size.x) * 2.0 - 1.0,
        1.0 - (f32(q.y) + 0.5) / f32(size.y) * 2.0,
        d,
        1.0,
    );
}

// View-space point seen at pixel p, and 1 in w where something was drawn there (0: background).
fn seen_at(p: vec2<i32>) -> vec4<f32> {
    let c = clip_at(p);
    let v = g.inv_proj * c;
    return vec4<f32>(v.xyz / v.w, select(1.0, 0.0, c.z >= 1.0));
}

// The view depth alone of `seen_at` (its z, and its w), for the smoothing's many reads.
fn seen_z_at(p: vec2<i32>) -> vec2<f32> {
    let c = clip_at(p);
    let m = g.inv_proj;
    let z = dot(vec4<f32>(m[0].z, m[1].z, m[2].z, m[3].z), c);
    let w = dot(vec4<f32>(m[0].w, m[1].w, m[2].w, m[3].w), c);
    return vec2<f32>(z / w, select(1.0, 0.0, c.z >= 1.0));
}

// Of the two one-pixel differences along `step`, the one on the same surface (the smaller
// change in depth): normals do not smear across silhouettes.
fn tangent(p: vec2<i32>, c: vec3<f32>, step: vec2<i32>) -> vec3<f32> {
    let ahead = seen_at(p + step).xyz - c;
    let behind = c - seen_at(p - step).xyz;
    return select(behind, ahead, abs(ahead.z) < abs(behind.z));
}

// The factor on the colour at this pixel: 1 in the open, lower where surfaces nearby rise
// above its tangent plane (the hollow between touching spheres, the floor under a grain).
// Samples on a disc of the occlusion's radius, turned by one of 16 angles across each 4x4
// tile of pixels: `shade_fs`'s 4x4 average then sees all 16, a smooth estimate of 256.
@fragment
fn occlusion_fs(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(frag.xy);
    let c = seen_at(p);
    // nothing drawn here, or no grain to reach with
    if c.w == 0.0 || g.occlusion_radius <= 0.0 {
        return vec4<f32>(1.0);
    }
    var n = normalize(cross(tangent(p, c.xyz, vec2<i32>(1, 0)), tangent(p, c.xyz, vec2<i32>(0, 1))));
    var to_eye = vec3<f32>(0.0, 0.0, 1.0);
    if g.ortho < 0.5 {
        to_eye = normalize(-c.xyz);
    }
    if dot(n, to_eye) < 0.0 {
        n = -n;
    }
    let reach = g.occlusion_radius;
    let reach_px = reach / px_at(-c.z);
    // one of 16 rotations of the pattern, from the pixel's place in its 4x4 tile
    let tile = (p.x & 3) + 4 * (p.y & 3);
    let turn = 0.39269908 * f32(tile);
    var occluded = 0.0;
    for (var i = 0u; i < OCCLUSION_SAMPLES; i++) {
        let t = (f32(i) + 0.5) / f32(OCCLUSION_SAMPLES);
        // the golden angle between samples, radii uniform over the disc's area
        let a = turn + f32(i) * 2.3999632;
        let offset = vec2<f32>(cos(a), sin(a)) * sqrt(t) * reach_px;
        let s = seen_at(p + vec2<i32>(round(offset)));
        if s.w == 0.0 {
            continue;
        }
        let v = s.xyz - c.xyz;
        let d2 = dot(v, v);
        // above the tangent plane (with a small bias against the surface's own curvature),
        // fading out beyond twice the reach
        let rise = max(dot(v, n) - 0.05 * reach, 0.0) * inverseSqrt(d2 + 1e-4 * reach * reach);
        occluded += rise * max(1.0 - d2 / (4.0 * reach * reach), 0.0);
    }
    let open = clamp(1.0 - 3.0 * occluded / f32(OCCLUSION_SAMPLES), 0.0, 1.0);
    return vec4<f32>(open, 0.0, 0.0, 1.0);
}

@group(1) @binding(1) var occlusion: texture_2d<f32>;

// The colour's factor: the occlusion averaged over the 4x4 tile around the pixel, from the
// pixels on the same surface only (a view depth within the occlusion's reach), so that no
// shadow bleeds across a silhouette.
@fragment
fn shade_fs(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(frag.xy);
    let c = seen_z_at(p);
    if c.y == 0.0 || g.occlusion_radius <= 0.0 {
        return vec4<f32>(1.0);
    }
    let size = vec2<i32>(textureDimensions(occlusion));
    var sum = 0.0;
    var weight = 0.0;
    for (var dy = -2; dy < 2; dy++) {
        for (var dx = -2; dx < 2; dx++) {
            let q = p + vec2<i32>(dx, dy);
            let s = seen_z_at(q);
            if s.y == 1.0 && abs(s.x - c.x) < g.occlusion_radius {
                sum += textureLoad(occlusion, clamp(q, vec2<i32>(0), size - 1), 0).r;
                weight += 1.0;
            }
        }
    }
    return vec4<f32>(vec3<f32>(sum / max(weight, 1.0)), 1.0);
}
