// The per-frame values that follow from named uniform fields (docs/architecture.md,
// "Per-frame fields"), so the CPU writes only the camera and the clock. Their numpy twins,
// kept as the reference for legends and picking: scene.interaction.ZoomLaw.scale and
// scene.timeline.event_fade (tests/test_layout.py holds both sides equal). zoom_factor()
// needs u_camera.

// The zoom law's radius factor for a camera at `eye` looking at `focus` (world):
// clip((|eye - focus| / fit distance) ** exponent, min, max); exponent 0: no law.
// select(), not if: a branch on params alone makes lavapipe recompile (layout.UNIFORM_SPACE).
fn zoom_law(law: ZoomLaw, eye: vec3<f32>, focus: vec3<f32>) -> f32 {
    let ratio = max(distance(eye, focus), 1e-30) / max(law.fit_distance, 1e-30);
    return select(clamp(pow(ratio, law.exponent), law.min_scale, law.max_scale), 1.0, law.exponent == 0.0);
}

fn zoom_factor(law: ZoomLaw) -> f32 {
    return zoom_law(law, u_camera.eye, u_camera.focus);
}

// The opacity factor of an event at time `t` by the layer's clock: 1 at `t`, falling linearly
// to 0 at t + window, 0 before t; 1 without a clock.
fn event_fade(events: Events, t: f32) -> f32 {
    let age = events.time - t;
    return select(select(0.0, 1.0 - age / events.window, age >= 0.0 && age <= events.window), 1.0, events.on == 0u);
}
