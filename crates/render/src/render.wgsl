// Instanced primitives of a talus frame. All geometry is built in view space (right-handed,
// camera looking down -z); colours are linear and the target is sRGB, so blending is linear.

struct Globals {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    // Pixel footprint in world units at view depth s: px.x + px.y * s.
    px: vec2<f32>,
    // 1 for orthographic views (2D, cut-away), 0 for perspective.
    ortho: f32,
    _pad: f32,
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
