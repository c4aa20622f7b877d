//! GPU against CPU serial: sum_y after 100 steps within 1e-5 relative, every
//! integrator, both GPU backends (GPU results agree within f32 round-off).

mod common;

use common::check_scene;
use hooke::hooke_mesh::{Resolution, Shape};

#[test]
fn cloth_50x50() {
    check_scene("cloth 50x50", &common::cloth(50, 50));
}

#[test]
fn cloth_200x200() {
    check_scene("cloth 200x200", &common::cloth(200, 200));
}

/// Every resolution of a tet shape.
fn check_shape(shape: Shape) {
    for res in [Resolution::Small, Resolution::Medium, Resolution::Large] {
        let scene = hooke::TetSpec::shape(shape, res).build::<f32>().expect("tet scene builds");
        check_scene(&format!("{shape:?} {res:?}").to_lowercase(), &scene);
    }
}

#[test]
fn tet_box() {
    check_shape(Shape::Box);
}

#[test]
fn tet_sphere() {
    check_shape(Shape::Sphere);
}

#[test]
fn tet_torus() {
    check_shape(Shape::Torus);
}
