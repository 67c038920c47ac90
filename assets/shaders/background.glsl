#version 330
// A soft vertical gradient behind the agent, drawn as one full-screen triangle.

#if defined VERTEX_SHADER

out float v_height;

void main() {
    vec2 corner = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    v_height = corner.y * 0.5 + 0.5;
    gl_Position = vec4(corner, 0.999, 1.0);
}

#elif defined FRAGMENT_SHADER

in float v_height;

uniform vec3 top_color;
uniform vec3 bottom_color;

out vec4 fragment;

void main() {
    vec3 color = mix(bottom_color, top_color, smoothstep(0.0, 1.0, v_height));
    fragment = vec4(pow(color, vec3(1.0 / 2.2)), 1.0);
}

#endif
