// The per-frame values that follow from named uniform fields (docs/architecture.md,
// "Per-frame fields"), so the CPU only writes the camera and the clock. Their numpy twins,
// kept as the reference for legends and picking: scene.interaction.ZoomLaw.scale and
// scene.timeline.event_fade. Needs u_camera.

// The zoom law's radius factor: clip((camera distance / fit distance) ** exponent, min, max),
// the camera distance |eye - focus| (world, as the fit distance); exponent 0: no law.
fn zoom_factor(law: ZoomLaw) -> f32 {
    if (law.exponent == 0.0) {
        return 1.0;
    }
    let ratio = max(distance(u_camera.eye, u_camera.focus), 1e-30) / max(law.fit_distance, 1e-30);
    return clamp(pow(ratio, law.exponent), law.min_scale, law.max_scale);
}

// The opacity factor of an event at time `t` by the layer's clock: 1 at `t`, falling linearly
// to 0 at t + window, 0 before t; 1 without a clock.
fn event_fade(events: Events, t: f32) -> f32 {
    if (events.on == 0u) {
        return 1.0;
    }
    let age = events.time - t;
    return select(0.0, 1.0 - age / events.window, age >= 0.0 && age <= events.window);
}
