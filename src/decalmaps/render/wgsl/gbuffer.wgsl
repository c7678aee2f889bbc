// The G-buffer of a surface with fewer vertices than pixels: each triangle's plane found in the
// vertex stage (3 invocations per triangle) rather than in every fragment.
const PLANE_PER_VERTEX: bool = true;
// #include gbuffer_body.wgsl
