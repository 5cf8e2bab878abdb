// One triangle covering the viewport; the full-screen passes (lighting, bloom, Compose) read
// their inputs with texelFetch at gl_FragCoord, so no coordinates are passed on.
void main() {
    const vec2 corners[3] = vec2[3](vec2(-1.0, -1.0), vec2(3.0, -1.0), vec2(-1.0, 3.0));
    gl_Position = vec4(corners[gl_VertexID], 0.0, 1.0);
}
