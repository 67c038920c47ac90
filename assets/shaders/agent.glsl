#version 330
// The agent: FAP displacement from a basis texture, linear-blend skinning, then soft
// three-point lighting with a material per vertex, output gamma-encoded (sRGB).

#define MAX_JOINTS 24
#define MAX_ACTIVE 64

#if defined VERTEX_SHADER

in vec3 in_position;
in vec3 in_normal;
in vec3 in_color;
in vec3 in_aux;
in ivec4 in_joints;
in vec4 in_weights;
in float in_material;
in float in_occlusion;
in int in_face;

uniform mat4 view_projection;
uniform mat4 joint_matrices[MAX_JOINTS];
// Only the FAPs that are non-zero this frame: their rows in the basis and their values.
uniform int active_count;
uniform int active_rows[MAX_ACTIVE];
uniform float active_values[MAX_ACTIVE];
// Basis texel (column, row): vertex f of FAP k is at (f % width, (2k) * rows_per_fap + f / width)
// for the position delta and one block further down for the normal delta.
uniform sampler2D basis;
uniform int basis_width;
uniform int basis_rows_per_fap;

out vec3 v_world;
out vec3 v_normal;
out vec3 v_color;
out vec3 v_aux;
flat out int v_material;
out float v_occlusion;

void main() {
    vec3 position = in_position;
    vec3 normal = in_normal;
    if (in_face >= 0) {
        ivec2 texel = ivec2(in_face % basis_width, in_face / basis_width);
        for (int i = 0; i < active_count; ++i) {
            int row = texel.y + 2 * active_rows[i] * basis_rows_per_fap;
            position += active_values[i] * texelFetch(basis, ivec2(texel.x, row), 0).xyz;
            normal += active_values[i]
                * texelFetch(basis, ivec2(texel.x, row + basis_rows_per_fap), 0).xyz;
        }
    }
    mat4 skin = in_weights.x * joint_matrices[in_joints.x]
        + in_weights.y * joint_matrices[in_joints.y]
        + in_weights.z * joint_matrices[in_joints.z]
        + in_weights.w * joint_matrices[in_joints.w];
    vec4 world = skin * vec4(position, 1.0);
    v_world = world.xyz;
    v_normal = mat3(skin) * normal;
    v_color = in_color;
    v_aux = in_aux;
    v_material = int(in_material + 0.5);
    v_occlusion = in_occlusion;
    gl_Position = view_projection * world;
}

#elif defined FRAGMENT_SHADER

#define SKIN 0
#define CLOTH 1
#define EYE 2
#define HAIR 3
#define MOUTH 4
#define TEETH 5
#define LIP 6
#define BROW 7

in vec3 v_world;
in vec3 v_normal;
in vec3 v_color;
in vec3 v_aux;
flat in int v_material;
in float v_occlusion;

uniform vec3 camera_position;
uniform vec3 key_direction;
uniform vec3 key_color;
uniform vec3 fill_direction;
uniform vec3 fill_color;
uniform vec3 rim_direction;
uniform vec3 rim_color;
uniform vec3 sky_color;
uniform vec3 ground_color;
uniform vec3 iris_color;
uniform vec3 lip_color;
uniform float mouth_y;
uniform float mouth_half_width;
uniform vec3 sclera_color;

out vec4 fragment;

// Wrapped diffuse: light bleeds past the terminator as in skin and cloth (a cheap stand-in
// for subsurface scattering that keeps the face soft).
float wrapped(vec3 n, vec3 l, float wrap) {
    return max((dot(n, l) + wrap) / (1.0 + wrap), 0.0);
}

float specular(vec3 n, vec3 l, vec3 v, float shininess) {
    vec3 h = normalize(l + v);
    return pow(max(dot(n, h), 0.0), shininess) * (shininess + 8.0) / 25.0;
}

vec3 eye_albedo(vec3 direction) {
    // direction: unit vector from the eye centre in the eye's frame, +z through the pupil.
    float off_axis = length(direction.xy);
    float iris = 1.0 - smoothstep(0.455, 0.49, off_axis);
    float pupil = 1.0 - smoothstep(0.19, 0.215, off_axis);
    float limbus = smoothstep(0.36, 0.48, off_axis);
    float angle = atan(direction.y, direction.x);
    float fibres = 0.85 + 0.15 * sin(angle * 37.0) * sin(angle * 11.0 + 1.7);
    vec3 iris_shade = iris_color * fibres * mix(1.35, 0.55, limbus);
    vec3 color = mix(sclera_color, iris_shade, iris);
    return mix(color, vec3(0.01), pupil) * step(0.0, direction.z);
}

// The lips' red (vermilion), from the rest position (x, y) of a skin point; the same borders
// as app.agent.landmarks, with a cupid's bow on the upper lip.
float lip_amount(vec3 aux) {
    if (aux.x != 0.0) {
        return max(aux.x, 0.0);
    }
    float x = abs(aux.y);
    float above = aux.z - mouth_y;
    float soft = 0.00055;
    if (above >= 0.0) {
        float t = clamp(x / (mouth_half_width + 0.001), 0.0, 1.0);
        float bow = 0.0012 * exp(-pow((x - 0.0045) / 0.003, 2.0)) - 0.0007 * exp(-pow(x / 0.0022, 2.0));
        float border = t < 1.0 ? 0.0078 * pow(1.0 - t * t, 0.55) + bow : 0.0;
        return smoothstep(border + soft, border - soft, above) * step(x, mouth_half_width + 0.001);
    }
    float t = clamp(x / (mouth_half_width - 0.001), 0.0, 1.0);
    float border = 0.0098 * pow(1.0 - t * t, 0.7);
    return smoothstep(-border - soft, -border + soft, above) * step(x, mouth_half_width);
}

void main() {
    vec3 n = normalize(v_normal);
    vec3 v = normalize(camera_position - v_world);
    if (!gl_FrontFacing) {
        n = -n;
    }
    vec3 albedo = v_color;
    float wrap = 0.25;
    float shine = 24.0;
    float gloss = 0.04;
    float rim_amount = 0.5;
    if (v_material == SKIN || v_material == LIP) {
        float lip = v_material == LIP ? lip_amount(v_aux) : 0.0;
        albedo = mix(albedo, lip_color, lip);
        wrap = 0.45;
        shine = mix(18.0, 40.0, lip);
        gloss = mix(0.05, 0.14, lip);
    } else if (v_material == CLOTH) {
        wrap = 0.35;
        gloss = 0.015;
        shine = 8.0;
    } else if (v_material == EYE) {
        albedo = eye_albedo(normalize(v_aux));
        wrap = 0.1;
        shine = 600.0;
        gloss = 0.9;
        rim_amount = 0.0;
    } else if (v_material == HAIR) {
        wrap = 0.3;
        shine = 28.0;
        gloss = 0.16;
    } else if (v_material == TEETH) {
        wrap = 0.3;
        shine = 60.0;
        gloss = 0.12;
        rim_amount = 0.0;
    } else if (v_material == MOUTH) {
        wrap = 0.5;
        shine = 30.0;
        gloss = 0.05;
        rim_amount = 0.0;
    } else if (v_material == BROW) {
        wrap = 0.4;
        gloss = 0.0;
        rim_amount = 0.2;
    }
    if (!gl_FrontFacing && v_material == HAIR) {
        albedo *= 0.45;
    }
    vec3 light = sky_color * (0.5 + 0.5 * n.y) + ground_color * (0.5 - 0.5 * n.y);
    light *= v_occlusion;
    vec3 shine_light = vec3(0.0);
    light += key_color * wrapped(n, key_direction, wrap);
    shine_light += key_color * specular(n, key_direction, v, shine);
    light += fill_color * wrapped(n, fill_direction, wrap);
    shine_light += 0.4 * fill_color * specular(n, fill_direction, v, shine);
    float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * max(dot(n, rim_direction) + 0.3, 0.0);
    light += rim_amount * rim_color * rim;
    vec3 color = albedo * light + gloss * shine_light * sqrt(v_occlusion);
    // Gentle filmic shoulder so highlights roll off instead of clipping.
    color = color / (1.0 + 0.15 * color);
    fragment = vec4(pow(clamp(color, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);
}

#endif
