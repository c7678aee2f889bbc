// The G-buffer of a dense surface (more vertex invocations than pixels, e.g. 10 M triangles at
// 720p): each fragment reads its triangle's plane, and the vertex stage, which is then the
// pass's cost, does no more than it must.
const PLANE_PER_VERTEX: bool = false;
// #include gbuffer_body.wgsl
