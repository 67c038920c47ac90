#version 330
// ImGui's screens: textured, vertex-coloured triangles in window pixels (y down), blended over
// the agent (app/desktop/imgui_gl.py).

#if defined VERTEX_SHADER

uniform vec2 display_size;

in vec2 in_position;
in vec2 in_uv;
in vec4 in_color;

out vec2 v_uv;
out vec4 v_color;

void main() {
    v_uv = in_uv;
    v_color = in_color;
    gl_Position = vec4(in_position / display_size * vec2(2.0, -2.0) + vec2(-1.0, 1.0), 0.0, 1.0);
}

#elif defined FRAGMENT_SHADER

uniform sampler2D atlas;

in vec2 v_uv;
in vec4 v_color;

out vec4 fragment;

void main() {
    fragment = v_color * texture(atlas, v_uv);
}

#endif
