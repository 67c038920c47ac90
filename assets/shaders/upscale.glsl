#version 330
// The agent's picture, drawn at a reduced internal resolution, stretched over the window's
// columns it covers (the viewport). A quad covers the viewport; each window pixel samples the
// picture with a Catmull-Rom cubic
// (sharper than bilinear: edges and eyelashes keep their contrast) in five bilinear fetches,
// the four corner taps of the 4×4 kernel dropped (their weights are tiny), or with one
// bilinear fetch where BILINEAR is defined.

#if defined VERTEX_SHADER

out vec2 uv;

void main() {
    // triangle strip: (0, 0), (1, 0), (0, 1), (1, 1)
    uv = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));
    gl_Position = vec4(uv * 2.0 - 1.0, 0.0, 1.0);
}

#elif defined FRAGMENT_SHADER

in vec2 uv;

uniform sampler2D picture;

out vec4 fragment;

#if defined BILINEAR

vec4 resample(vec2 at) {
    return textureLod(picture, at, 0.0);
}

#else

vec4 resample(vec2 at) {
    vec2 size = vec2(textureSize(picture, 0));
    vec2 position = at * size;
    vec2 centre = floor(position - 0.5) + 0.5;
    vec2 f = position - centre;
    vec2 f2 = f * f;
    vec2 f3 = f2 * f;
    vec2 w0 = -0.5 * f3 + f2 - 0.5 * f;
    vec2 w1 = 1.5 * f3 - 2.5 * f2 + 1.0;
    vec2 w2 = -1.5 * f3 + 2.0 * f2 + 0.5 * f;
    vec2 w3 = 0.5 * f3 - 0.5 * f2;
    // the two middle taps as one bilinear fetch placed between them by their weights
    vec2 w12 = w1 + w2;
    vec2 t12 = (centre + w2 / w12) / size;
    vec2 t0 = (centre - 1.0) / size;
    vec2 t3 = (centre + 2.0) / size;
    vec4 color = textureLod(picture, vec2(t12.x, t0.y), 0.0) * (w12.x * w0.y)
        + textureLod(picture, vec2(t0.x, t12.y), 0.0) * (w0.x * w12.y)
        + textureLod(picture, t12, 0.0) * (w12.x * w12.y)
        + textureLod(picture, vec2(t3.x, t12.y), 0.0) * (w3.x * w12.y)
        + textureLod(picture, vec2(t12.x, t3.y), 0.0) * (w12.x * w3.y);
    float total = w12.x * w0.y + w0.x * w12.y + w12.x * w12.y + w3.x * w12.y + w12.x * w3.y;
    return color / total;
}

#endif

void main() {
    fragment = vec4(resample(uv).rgb, 1.0);
}

#endif
