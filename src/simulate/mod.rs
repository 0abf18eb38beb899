//! Closed-loop simulation of a hydraulic manipulator: the plant of vdc-control.md §3
//! ([`plant`]) and its fixed-step integration with the energy bookkeeping ([`integrator`]).
//!
//! ```
//! use vdcgen::codegen::model::Model;
//! use vdcgen::engine::GeneratedEngine;
//! use vdcgen::simulate::{Plant, PlantOptions, Simulator};
//!
//! let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
//! let engine = Box::new(GeneratedEngine::for_model(&model).unwrap());
//! let mut plant = Plant::new(&model, engine, PlantOptions::published(&model)).unwrap();
//! let home = model.home();
//! let (pa, pb) = plant.rest_pressures(&home).unwrap();
//! let x0 = plant.initial_state(&home, &pa, &pb).unwrap();
//! let mut sim = Simulator::new(plant, x0, 1e-3).unwrap();
//! for _ in 0..100 {
//!     sim.tick(&[0.0; 3], &[]).unwrap(); // valves closed: the crane stays (nearly) at rest
//! }
//! let theta = &sim.state()[sim.plant().layout().theta()];
//! assert!(theta.iter().zip(&home).all(|(a, b)| (a - b).abs() < 1e-3));
//! ```

pub mod closed_loop;
#[cfg(feature = "plot")]
pub mod figure;
pub mod integrator;
pub mod plant;
pub mod sweep;
pub mod words;

pub use integrator::{mechanical_energy, Balance, Simulator, SimulatorSnapshot};
pub use plant::{
    EndStops, Hold, Layout, Outputs, Plant, PlantError, PlantOptions, PlantSnapshot, PressureLimit, Work,
};
