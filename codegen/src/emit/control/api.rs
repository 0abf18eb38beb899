//! The user's API around the step functions: `Measurement` (θ̇ optional), `Reference` (either
//! mode), `Controller` (state committed only on success).

use super::{doc, field, nest, size, slot_type};
use crate::control::layout::{ControlLayout, Group};
use crate::emit::GenerateError;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// The slot of the measurement saying whether `theta_dot` was measured (1) or is to be
/// differenced from the filtered θ (0).
const MEASURED_FLAG: &str = "theta_dot_measured";

/// The user's API around the step functions: `Measurement` (θ̇ optional), `Reference` (either
/// mode), `Controller` (state committed only on success).
pub(super) fn user_api(
    joint: &ControlLayout,
    cartesian: &ControlLayout,
) -> Result<TokenStream, GenerateError> {
    // Measurement: the raw slots, θ̇ an Option, without the flag.
    let mut fields = Vec::new();
    let mut raw = Vec::new();
    let mut from_raw = Vec::new();
    for s in joint.slots(Group::Measurement) {
        let (f, ty, d) = (field(s)?, slot_type(&s.dims), doc(s));
        match s.name {
            MEASURED_FLAG => raw.push(quote!(#f: if self.theta_dot.is_some() { 1.0 } else { 0.0 },)),
            "theta_dot" => {
                let flag = format_ident!("{MEASURED_FLAG}");
                from_raw.push(quote!(theta_dot: if raw.#flag > 0.0 { Some(raw.theta_dot) } else { None },));
                let zero = nest(&s.dims, &vec![quote!(0.0); size(s)]);
                fields.push(quote! {
                    /// Coordinate rates, rad/s or m/s, when measured; `None`: the controller
                    /// differences its filtered θ (two samples apart, as published).
                    pub theta_dot: Option<#ty>,
                });
                raw.push(quote!(theta_dot: self.theta_dot.unwrap_or(#zero),));
            }
            _ => {
                fields.push(quote!(#[doc = #d] pub #f: #ty,));
                raw.push(quote!(#f: self.#f,));
                from_raw.push(quote!(#f: raw.#f,));
            }
        }
    }
    let variant = |l: &ControlLayout, name: &str| -> Result<(TokenStream, TokenStream), GenerateError> {
        let mut fs = Vec::new();
        let mut names = Vec::new();
        for s in l.slots(Group::Reference) {
            let (f, ty, d) = (field(s)?, slot_type(&s.dims), doc(s));
            fs.push(quote!(#[doc = #d] #f: #ty,));
            names.push(f);
        }
        let v = format_ident!("{name}");
        Ok((quote!(#(#fs)*), quote!(Reference::#v { #(#names),* })))
    };
    let (jfields, jpat) = variant(joint, "Joint")?;
    let (cfields, cpat) = variant(cartesian, "Cartesian")?;
    let jnames = joint.slots(Group::Reference).map(field).collect::<Result<Vec<_>, _>>()?;
    let cnames = cartesian.slots(Group::Reference).map(field).collect::<Result<Vec<_>, _>>()?;
    // A fresh state: the layout's, with every estimate at the configuration's initial value
    // (`<x>_estimate` from `<x>_initial`), so a configuration changed at run time starts there.
    let mut seeds = Vec::new();
    for s in joint.slots(Group::State) {
        if let Some(base) = s.name.strip_suffix("_estimate") {
            let init = format!("{base}_initial");
            if let Some(c) = joint.slots(Group::Config).find(|c| c.name == init && c.dims == s.dims) {
                let (fs, fc) = (field(s)?, field(c)?);
                seeds.push(quote!(state.#fs = config.#fc;));
            }
        }
    }
    Ok(quote! {
        /// One tick's measurement (SI units: rad, m, Pa).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Measurement {
            #(#fields)*
        }

        impl Measurement {
            /// The raw form the step functions read.
            pub fn raw(&self) -> RawMeasurement {
                RawMeasurement { #(#raw)* }
            }

            /// The measurement of a raw one (θ̇ measured when its flag is positive).
            pub fn from_raw(raw: &RawMeasurement) -> Self {
                Measurement { #(#from_raw)* }
            }
        }

        impl From<JointReference> for Reference {
            fn from(r: JointReference) -> Self {
                let JointReference { #(#jnames),* } = r;
                #jpat
            }
        }

        impl From<CartesianReference> for Reference {
            fn from(r: CartesianReference) -> Self {
                let CartesianReference { #(#cnames),* } = r;
                #cpat
            }
        }

        /// The desired motion of one tick.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum Reference {
            /// Joint mode: the coordinates follow θ_d (vdc-control.md §2.2).
            Joint { #jfields },
            /// Cartesian mode: the end effector's origin follows p_d in world axes.
            Cartesian { #cfields },
        }

        impl ControllerState {
            /// A fresh controller's state for `config`: nothing filtered yet, every estimate at
            /// its initial value.
            pub fn initial(config: &ControllerConfig) -> Self {
                let mut state = INITIAL_CONTROLLER_STATE;
                #(#seeds)*
                let _ = config;
                state
            }
        }

        /// The VDC controller of this manipulator: fixed-size state, no
        /// allocation, no panics. Call [`Controller::step`] once per sample period
        /// (`ControllerConfig::sample_time`).
        #[derive(Debug, Clone)]
        pub struct Controller {
            config: ControllerConfig,
            /// Two states: the current one and the one a tick writes, swapped on success (so a
            /// failed tick leaves the controller as it was, without copying the state).
            states: [ControllerState; 2],
            current: usize,
        }

        impl Controller {
            /// A fresh controller with `config` (its estimates at their initial values).
            pub fn new(config: &ControllerConfig) -> Self {
                let state = ControllerState::initial(config);
                Controller { config: *config, states: [state, state], current: 0 }
            }

            /// A controller resumed from `state`.
            pub fn with_state(config: &ControllerConfig, state: &ControllerState) -> Self {
                Controller { config: *config, states: [*state, *state], current: 0 }
            }

            /// Back to a fresh controller (same configuration).
            pub fn reset(&mut self) {
                *self = Controller::new(&self.config);
            }

            /// The configuration.
            pub fn config(&self) -> &ControllerConfig {
                &self.config
            }

            /// The state after the last successful tick.
            pub fn state(&self) -> &ControllerState {
                match self.current {
                    0 => &self.states[0],
                    _ => &self.states[1],
                }
            }

            /// One tick: the command for `measurement` and `reference`; the state advances only
            /// when it is `Ok`. On an error apply [`SafeCommand::safe_command`].
            ///
            /// # Errors
            /// A measurement or reference value that is not finite, a pressure outside
            /// `[0, 2 ×` the model's supply pressure`]`, a coordinate outside `COORDINATE_RANGES`;
            /// a command or next state that is not finite.
            pub fn step(&mut self, measurement: &Measurement, reference: &Reference) -> Result<Command, ControlError> {
                let raw = measurement.raw();
                let mut command = Command::ZERO;
                let [a, b] = &mut self.states;
                let (from, to) = match self.current {
                    0 => (&*a, b),
                    _ => (&*b, a),
                };
                match *reference {
                    #jpat => control_step_joint(&self.config, from, &raw, &JointReference { #(#jnames),* }, to, &mut command)?,
                    #cpat => control_step_cartesian(&self.config, from, &raw, &CartesianReference { #(#cnames),* }, to, &mut command)?,
                }
                self.current ^= 1;
                Ok(command)
            }
        }
    })
}
