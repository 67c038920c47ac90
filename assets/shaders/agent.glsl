#version 330
// The agent: linear-blend skinning of the (already FAP-deformed) mesh, soft three-point
// lighting, output gamma-encoded (sRGB; per vertex except in the eyes: the gradients between
// vertices are gentle enough that interpolating encoded colours shows no difference).
//
// The renderer compiles this program once per pass, with one of SKIN_PASS (the head's skin
// and lips), EYE_PASS (the eyeballs) or PLAIN_PASS (everything else) defined, and TWO_SIDED
// for batches seen from both sides (not culled): a culled batch neither lights nor
// interpolates a back side. FOUR_JOINTS skins with four joints a vertex, not three (no vertex
// of the agents has four). llvmpipe runs
// both sides of a branch, so each pass carries only the work its pixels need: lighting is
// evaluated per vertex (the mesh is dense where light changes); only the eyes (iris,
// catchlight) are lit per pixel, and the lips' vermilion border is drawn per pixel.

#define MAX_JOINTS 24

uniform vec3 camera_position;
uniform vec3 key_direction;
uniform vec3 key_color;
uniform vec3 fill_direction;
uniform vec3 fill_color;
uniform vec3 rim_direction;
uniform vec3 rim_color;
uniform vec3 sky_color;
uniform vec3 ground_color;

// Wrapped diffuse: light bleeds past the terminator as in skin and cloth (a cheap stand-in
// for subsurface scattering that keeps the face soft).
float wrapped(vec3 n, vec3 l, float wrap) {
    return max((dot(n, l) + wrap) / (1.0 + wrap), 0.0);
}

float specular(vec3 n, vec3 l, vec3 v, float shininess) {
    vec3 h = normalize(l + v);
    return pow(max(dot(n, h), 0.0), shininess) * (shininess + 8.0) / 25.0;
}

vec3 encode(vec3 color) {
    // gentle filmic shoulder so highlights roll off instead of clipping, then sRGB gamma; the
    // shoulder scales all three channels alike, so lit skin keeps its hue (the cheeks' and the
    // lips' red does not bleach towards white where the key light is brightest)
    color = color / (1.0 + 0.17 * max(max(color.r, color.g), color.b));
    return pow(clamp(color, 0.0, 1.0), vec3(1.0 / 2.2));
}

#if defined VERTEX_SHADER

in vec3 in_position;
in vec3 in_normal;
in vec3 in_color;
in vec3 in_aux;
in vec4 in_joints;
in vec4 in_weights;
// wrap, shininess, gloss, rim amount
in vec4 in_shading;
in float in_occlusion;

uniform mat4 view_projection;
uniform mat4 joint_matrices[MAX_JOINTS];
#if defined TWO_SIDED
const bool two_sided = true;
#else
const bool two_sided = false;
#endif

#if defined EYE_PASS
out vec3 v_aux;
out vec3 v_normal;
out vec3 v_world;
#elif defined SKIN_PASS
// the skin's and the lips' lit colours (linear), and where this point lies against the lips'
// borders (see lip_amount)
out vec3 v_skin;
out vec3 v_lip;
centroid out vec3 v_aux;
// the crow's feet (see crow_feet): the phase of their creases and how deep they are here
out vec2 v_crow;
uniform vec3 lip_color;
uniform vec2 lip_specular;
// the left and right cheeks' raise (0..1), and the left eye's outer corner at rest (m)
uniform vec2 crinkle;
uniform vec2 canthus;
#else
// lit colour of the outer side and, for open shells, of the inner side
out vec3 v_color;
#if defined TWO_SIDED
out vec3 v_back;
#endif
#endif

// Diffuse light and specular shine (linear) of a surface point with normal n, view v.
vec3 diffuse(vec3 n, vec3 v) {
    float wrap = in_shading.x;
    vec3 light = (sky_color * (0.5 + 0.5 * n.y) + ground_color * (0.5 - 0.5 * n.y)) * in_occlusion;
    light += key_color * wrapped(n, key_direction, wrap);
    light += fill_color * wrapped(n, fill_direction, wrap);
    float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * max(dot(n, rim_direction) + 0.3, 0.0);
    return light + in_shading.w * rim_color * rim;
}

#if defined SKIN_PASS
// Crow's feet: fine creases fanning out from the eye's outer corner, deepening as that side's
// cheek rises (AU6). Where they lie and how deep is smooth enough to interpolate from the
// vertices; the creases themselves are drawn per pixel from the interpolated phase, so they
// stay crisp where the mesh is coarser than they are.
vec2 crow_feet(vec3 position) {
    float side = position.x >= 0.0 ? 1.0 : -1.0;
    // millimetres from this side's outer eye corner, +x away from the eye
    vec2 p = (vec2(position.x * side, position.y) - canthus) * 1000.0;
    float r = length(p);
    float angle = atan(p.y, max(p.x, 0.001));
    float fan = smoothstep(2.0, 4.5, r) * (1.0 - smoothstep(7.0, 13.0, r))
        * smoothstep(0.0, 2.5, p.x) * (1.0 - smoothstep(0.55, 0.95, abs(angle + 0.15)));
    float raised = (side > 0.0 ? crinkle.x : crinkle.y) * step(0.02, position.z);
    // the phase in turns: one crease per turn
    return vec2((angle * 13.0 - r * 0.12) * 0.15915494, fan * raised);
}
#endif

vec3 shine(vec3 n, vec3 v, float shininess) {
    return (key_color * specular(n, key_direction, v, shininess)
        + 0.4 * fill_color * specular(n, fill_direction, v, shininess)) * sqrt(in_occlusion);
}

void main() {
    // joints are fetched per vertex (a gather on llvmpipe): no more than the mesh needs
    mat4 skin = in_weights.x * joint_matrices[int(in_joints.x)]
        + in_weights.y * joint_matrices[int(in_joints.y)]
        + in_weights.z * joint_matrices[int(in_joints.z)]
#if defined FOUR_JOINTS
        + in_weights.w * joint_matrices[int(in_joints.w)]
#endif
        ;
    vec4 world = skin * vec4(in_position, 1.0);
    vec3 n = normalize(mat3(skin) * in_normal);
    gl_Position = view_projection * world;
#if defined EYE_PASS
    v_aux = in_aux;
    // the direction from the eye's centre: interpolated and normalised per pixel it is the
    // sphere's exact normal, so the catchlight stays round
    v_normal = mat3(skin) * in_aux;
    v_world = world.xyz;
#else
    vec3 v = normalize(camera_position - world.xyz);
#if defined SKIN_PASS
    // the inner lips curl into the mouth: light the side that faces the camera
    n *= two_sided && dot(n, v) < -0.05 ? -1.0 : 1.0;
    vec3 light = diffuse(n, v);
    v_skin = encode(in_color * light + in_shading.z * shine(n, v, in_shading.y));
    v_lip = encode(lip_color * light + lip_specular.y * shine(n, v, lip_specular.x));
    v_aux = in_aux;
    v_crow = crow_feet(in_position);
#else
    v_color = encode(in_color * diffuse(n, v) + in_shading.z * shine(n, v, in_shading.y));
#if defined TWO_SIDED
    // the fragment picks the side by the triangle's facing, so silhouettes never flip; the
    // inside of the hair is in its own shadow
    v_back = encode(0.45 * in_color * diffuse(-n, v) + in_shading.z * shine(-n, v, in_shading.y));
#endif
#endif
#endif
}

#elif defined FRAGMENT_SHADER

#if defined EYE_PASS
in vec3 v_aux;
in vec3 v_normal;
in vec3 v_world;
#elif defined SKIN_PASS
in vec3 v_skin;
in vec3 v_lip;
centroid in vec3 v_aux;
in vec2 v_crow;
#else
in vec3 v_color;
#if defined TWO_SIDED
in vec3 v_back;
#endif
#endif

uniform vec3 iris_color;
uniform vec3 sclera_color;

out vec4 fragment;

#if defined EYE_PASS
vec3 eye_albedo(vec3 direction) {
    // direction: unit vector from the eye centre in the eye's frame, +z through the pupil.
    float off_axis = length(direction.xy);
    float iris = 1.0 - smoothstep(0.47, 0.50, off_axis);
    float pupil = 1.0 - smoothstep(0.2, 0.225, off_axis);
    float limbus = smoothstep(0.34, 0.49, off_axis);
    float rays = 0.88 + 0.12 * sin(direction.x * 90.0) * sin(direction.y * 70.0 + 1.7);
    vec3 iris_shade = iris_color * rays * mix(1.45, 0.5, limbus);
    vec3 color = mix(sclera_color, iris_shade, iris);
    return mix(color, vec3(0.012), pupil) * step(0.0, direction.z);
}

void main() {
    vec3 v = normalize(camera_position - v_world);
    vec3 n = normalize(v_normal);
    vec3 albedo = eye_albedo(normalize(v_aux));
    vec3 light = sky_color * 0.8 + key_color * wrapped(n, key_direction, 0.3)
        + fill_color * wrapped(n, fill_direction, 0.3);
    // A crisp catchlight on the cornea, up and to the key light's side of the pupil wherever
    // the camera is (a lit room's window in the eye: it makes the eyes look alive), and a
    // faint one of the fill light.
    vec3 right = normalize(cross(v, vec3(0.0, 1.0, 0.0)));
    vec3 up = cross(right, v);
    vec3 window = normalize(v + 0.2 * up - 0.15 * right * sign(dot(right, key_direction)));
    float glint = smoothstep(0.9955, 0.9975, dot(n, window));
    float fill_glint = smoothstep(0.997, 0.9985, dot(n, normalize(fill_direction + v)));
    vec3 color = albedo * light + vec3(1.4) * glint + vec3(0.3) * fill_glint;
    fragment = vec4(encode(color), 1.0);
}

#elif defined SKIN_PASS
void main() {
    // v_aux: height above the mouth line at rest, and the upper and lower lip's border there
    // (interpolated per vertex: the borders vary slowly along the mouth), so the vermilion's
    // edge is crisp at any tessellation.
    float border = v_aux.x >= 0.0 ? v_aux.y : v_aux.z;
    float lip = smoothstep(-0.00055, 0.00055, border - abs(v_aux.x));
    // a triangle wave, cubed: cheaper than a cosine on llvmpipe and as soft at this size
    float crease = 1.0 - abs(2.0 * fract(v_crow.x) - 1.0);
    fragment = vec4(mix(v_skin, v_lip, lip) * (1.0 - 0.2 * v_crow.y * crease * crease * crease), 1.0);
}

#else
void main() {
#if defined TWO_SIDED
    fragment = vec4(gl_FrontFacing ? v_color : v_back, 1.0);
#else
    fragment = vec4(v_color, 1.0);
#endif
}
#endif

#endif
