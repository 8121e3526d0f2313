// Mesh instances: textured, headlight-lit or unlit colour (fs_main), and the picking pass
// (fs_pick) that writes the instance's pick ID, the world point and the geometric normal.
// Colours are linear; the colour target is sRGB, so the hardware encodes on write.

struct Globals {
    view_proj: mat4x4<f32>,
    // xyz: eye position (world).
    eye: vec4<f32>,
    // x: ambient term of the lit shading.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(1) @binding(0) var base_texture: texture_2d<f32>;
@group(1) @binding(1) var base_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    // Model matrix columns.
    @location(3) m0: vec4<f32>,
    @location(4) m1: vec4<f32>,
    @location(5) m2: vec4<f32>,
    @location(6) m3: vec4<f32>,
    // Normal matrix (inverse transpose of the model's 3x3) columns.
    @location(7) n0: vec4<f32>,
    @location(8) n1: vec4<f32>,
    @location(9) n2: vec4<f32>,
    @location(10) colour: vec4<f32>,
    // x: 1 when lit, y: pick ID.
    @location(11) info: vec4<u32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) colour: vec4<f32>,
    @location(4) @interpolate(flat) info: vec4<u32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    let model = mat4x4<f32>(v.m0, v.m1, v.m2, v.m3);
    let normal_matrix = mat3x3<f32>(v.n0.xyz, v.n1.xyz, v.n2.xyz);
    let world = model * vec4<f32>(v.position, 1.0);
    var out: VertexOut;
    out.clip = globals.view_proj * world;
    out.world = world.xyz;
    out.normal = normal_matrix * v.normal;
    out.uv = v.uv;
    out.colour = v.colour;
    out.info = v.info;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    // v = 0 is the bottom row of the image (OBJ convention); texture rows run top to bottom.
    let texel = textureSample(base_texture, base_sampler, vec2<f32>(in.uv.x, 1.0 - in.uv.y));
    let base = texel * in.colour;
    var shade = 1.0;
    if in.info.x == 1u {
        let n = normalize(in.normal);
        let l = normalize(globals.eye.xyz - in.world);
        let ambient = globals.params.x;
        // Two-sided: scans have holes and thin walls seen from behind.
        shade = ambient + (1.0 - ambient) * abs(dot(n, l));
    }
    return vec4<f32>(base.rgb * shade, base.a);
}

struct PickOut {
    @location(0) id: u32,
    @location(1) point: vec4<f32>,
    @location(2) normal: vec4<f32>,
};

@fragment
fn fs_pick(in: VertexOut) -> PickOut {
    // The triangle's own plane from the screen-space derivatives of the world position (exact
    // within one triangle), turned to the side its interpolated vertex normal is on.
    var n = normalize(cross(dpdx(in.world), dpdy(in.world)));
    if dot(n, in.normal) < 0.0 {
        n = -n;
    }
    var out: PickOut;
    out.id = in.info.y;
    out.point = vec4<f32>(in.world, 1.0);
    out.normal = vec4<f32>(n, 0.0);
    return out;
}
