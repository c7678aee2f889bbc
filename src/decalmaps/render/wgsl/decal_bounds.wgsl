// A decal's radius this frame and the screen bounds of its sphere: what both the bounding-quad
// draw (`direct`, raster form) and the tile binning (`direct`, tiled form) need, so both see
// the same footprint. Needs only u_camera, u_layer and the decal record.
// #include frame.wgsl

fn decal_radius(decal: Decal) -> f32 {
    return decal.radius * zoom_factor(u_layer.zoom);
}

struct DecalBounds {
    tan_x: vec2<f32>,  // view-space x/z of the silhouette's left and right tangents
    tan_y: vec2<f32>,  // view-space y/z of its bottom and top tangents
    zq: f32,           // a view depth in front of every sphere point
    full: bool,        // the sphere reaches behind the eye plane: the bounds are the whole screen
};

// Exact x/z and y/z bounds of the sphere's silhouette (tangent lines from the eye in the xz
// and yz planes of view space), and the plane z = zq in front of the sphere they are laid on.
fn decal_bounds(decal: Decal) -> DecalBounds {
    let R = decal_radius(decal);
    let cv = (u_camera.view * vec4<f32>(decal.center, 1.0)).xyz;  // view
    let z = -cv.z;  // depth of the centre in front of the eye
    var b: DecalBounds;
    let lx = cv.x * cv.x + z * z - R * R;
    let ly = cv.y * cv.y + z * z - R * R;
    b.full = z <= R * 1.0001 || lx <= 0.0 || ly <= 0.0;
    if (b.full) {
        return b;
    }
    let den = z * z - R * R;
    b.tan_x = (cv.x * z + vec2<f32>(-1.0, 1.0) * R * sqrt(lx)) / den;
    b.tan_y = (cv.y * z + vec2<f32>(-1.0, 1.0) * R * sqrt(ly)) / den;
    b.zq = max((z - R) * 0.9999, u_camera.near * 1.0001);
    return b;
}
