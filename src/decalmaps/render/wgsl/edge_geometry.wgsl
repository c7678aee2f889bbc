// The edge AA's second pass, drawn behind the first pass's mark (vs_behind, at depth 0.5, so it
// runs where the mask holds 0): of the pixels with contrast, those on a geometric edge of the
// G-buffer move the mask to 0.5, where the last pass (edge_aa.wgsl) smooths them; the others
// are discarded.
// #include edge_common.wgsl

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) {
    if (!geometric_edge(vec2<i32>(frag.xy))) {
        discard;
    }
}
