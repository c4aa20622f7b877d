//! Hooke's simulation core: a mass-spring [`Model`] apart from its changing
//! [`State`], integrators written once against a [`Backend`], and the CPU
//! backends (`serial`, `threads`, and the paper's `paper-mutex` baseline).
//!
//! ```
//! use hooke::{ClothSpec, Cpu, IntegratorKind, Simulation};
//! let scene = ClothSpec::new(20, 20).build::<f32>().unwrap();
//! let mut sim = Simulation::new(scene, IntegratorKind::Euler, Box::new(Cpu::serial()), None).unwrap();
//! sim.run(10).unwrap();
//! assert!(sim.state().pos.sum_f64()[1] < 0.0); // it falls
//! ```

pub mod active;
pub mod backend;
pub mod cpu;
pub mod energy;
mod exec;
pub mod force;
pub mod integrator;
pub mod lincomb;
pub mod model;
pub mod mutex;
mod real;
pub mod scene;
pub mod sim;
pub mod simd;
pub mod state;
pub mod stepper;
pub mod strain;
pub mod study;
pub mod timestep;
mod vec3s;

pub use active::ActiveSet;
pub use backend::{Backend, Block, Chain, ChainRows, Out, PhaseTimes, Work};
pub use cpu::{BackendError, Cpu, Layout};
pub use integrator::{
    GlobalSolve, ImplicitEuler, Integrator, IntegratorKind, Projective, ProjectiveSettings, Scheme, SolverStats,
};
pub use model::{Model, Springs};
pub use mutex::PaperMutex;
pub use real::Real;
pub use scene::{
    ClothSpec, Contact, DropSpec, Geometry, Mass, Scene, SceneError, SceneKind, SceneParams, Size, TetMaterial, TetSpec,
};
pub use sim::{SimError, Simulation, SleepPolicy};
pub use simd::SimdLevel;
pub use state::State;
pub use stepper::Stepper;
pub use timestep::TimeStep;
pub use vec3s::Vec3s;

pub use hooke_mesh;
