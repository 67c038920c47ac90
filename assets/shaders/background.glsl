#version 330
// A soft vertical gradient behind the agent: a strip of ROWS bands across the screen, drawn
// after the agent at the far plane so the depth test skips every pixel the agent covers. The
// colour is eased and gamma-encoded per vertex; bands are thin enough that the linear
// interpolation between them shows no steps.

#if defined VERTEX_SHADER

uniform vec3 top_color;
uniform vec3 bottom_color;
uniform int rows;
// -1 draws upside down (offscreen frames are drawn so that they read back top row first)
uniform float flip;

out vec3 v_color;

void main() {
    // triangle strip: vertex 2i is the left end of row boundary i, 2i + 1 the right end
    float height = float(gl_VertexID / 2) / float(rows);
    float x = float(gl_VertexID % 2) * 2.0 - 1.0;
    vec3 color = mix(bottom_color, top_color, smoothstep(0.0, 1.0, height));
    v_color = pow(color, vec3(1.0 / 2.2));
    gl_Position = vec4(x, flip * (height * 2.0 - 1.0), 0.999, 1.0);
}

#elif defined FRAGMENT_SHADER

in vec3 v_color;

out vec4 fragment;

void main() {
    fragment = vec4(v_color, 1.0);
}

#endif
