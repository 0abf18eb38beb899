//! What the generated functions return, as one named structure: the traced nodes of every
//! output ([`Outputs::of`]), flattened into the graph roots a function computes
//! ([`Outputs::iter`]) and, once emitted, the same fields as the generated `Solution` literal
//! ([`solution`]).

use crate::symbolic::Sym;
use crate::trace::Traced;
use proc_macro2::TokenStream;
use quote::quote;

/// Every output of `evaluate`, field for field the generated `Solution`.
#[derive(Debug, Clone, PartialEq)]
pub struct Outputs<T> {
    /// Cylinder forces, model order.
    pub actuator_forces: Vec<T>,
    /// Drive torques, model order.
    pub actuator_torques: Vec<T>,
    /// Cylinder strokes.
    pub strokes: Vec<T>,
    /// Stroke rates.
    pub stroke_rates: Vec<T>,
    /// Stroke accelerations.
    pub stroke_accelerations: Vec<T>,
    /// Velocity `[v; ω]` of every frame.
    pub velocity: Vec<[T; 6]>,
    /// Time derivative of every frame's velocity coordinates.
    pub acceleration: Vec<[T; 6]>,
    /// Force `[f; m]` the parent side exerts on every frame.
    pub force: Vec<[T; 6]>,
    /// World position of every frame's origin.
    pub position: Vec<[T; 3]>,
    /// World rotation of every frame, by rows.
    pub rotation: Vec<[[T; 3]; 3]>,
    /// The base reaction, world coordinates, about the world origin.
    pub base_reaction: [T; 6],
}

impl Outputs<Sym> {
    /// The traced nodes of every output.
    pub fn of(t: &Traced) -> Self {
        let ws = &t.ws;
        Outputs {
            actuator_forces: ws.actuator.clone(),
            actuator_torques: ws.torque.clone(),
            strokes: ws.stroke.iter().map(|s| s.pos).collect(),
            stroke_rates: ws.stroke.iter().map(|s| s.vel).collect(),
            stroke_accelerations: ws.stroke.iter().map(|s| s.acc).collect(),
            velocity: ws.vel.iter().map(|v| v.to_array()).collect(),
            acceleration: ws.acc.iter().map(|a| a.to_array()).collect(),
            force: ws.force.iter().map(|f| f.to_array()).collect(),
            position: ws.world_pos.iter().map(|p| [p.x, p.y, p.z]).collect(),
            rotation: ws
                .world_rot
                .iter()
                .map(|r| [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]))
                .collect(),
            base_reaction: t.base_reaction.to_array(),
        }
    }
}

impl<T> Outputs<T> {
    /// Every output, field by field in declaration order (the roots of `evaluate`).
    pub fn iter(&self) -> impl Iterator<Item = &T> {
        self.actuator_forces
            .iter()
            .chain(&self.actuator_torques)
            .chain(&self.strokes)
            .chain(&self.stroke_rates)
            .chain(&self.stroke_accelerations)
            .chain(self.velocity.iter().flatten())
            .chain(self.acceleration.iter().flatten())
            .chain(self.force.iter().flatten())
            .chain(self.position.iter().flatten())
            .chain(self.rotation.iter().flatten().flatten())
            .chain(&self.base_reaction)
    }

    /// The same structure with every output mapped through `f`.
    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> Outputs<U> {
        let mut list = |v: &[T]| v.iter().map(&mut f).collect::<Vec<U>>();
        let (actuator_forces, actuator_torques) = (list(&self.actuator_forces), list(&self.actuator_torques));
        let (strokes, stroke_rates) = (list(&self.strokes), list(&self.stroke_rates));
        let stroke_accelerations = list(&self.stroke_accelerations);
        let velocity = self.velocity.iter().map(|a| a.each_ref().map(&mut f)).collect();
        let acceleration = self.acceleration.iter().map(|a| a.each_ref().map(&mut f)).collect();
        let force = self.force.iter().map(|a| a.each_ref().map(&mut f)).collect();
        let position = self.position.iter().map(|a| a.each_ref().map(&mut f)).collect();
        let rotation = self.rotation.iter().map(|m| m.each_ref().map(|r| r.each_ref().map(&mut f))).collect();
        let base_reaction = self.base_reaction.each_ref().map(&mut f);
        Outputs {
            actuator_forces,
            actuator_torques,
            strokes,
            stroke_rates,
            stroke_accelerations,
            velocity,
            acceleration,
            force,
            position,
            rotation,
            base_reaction,
        }
    }

    /// [`Outputs::map`] through a fallible `f`: its first error, if any.
    pub fn try_map<U: Default, E>(&self, mut f: impl FnMut(&T) -> Result<U, E>) -> Result<Outputs<U>, E> {
        let mut first = None;
        let out = self.map(|x| {
            f(x).unwrap_or_else(|e| {
                first.get_or_insert(e);
                U::default()
            })
        });
        first.map_or(Ok(out), Err)
    }
}

/// The generated `Solution { … }` literal of emitted outputs.
pub fn solution(o: &Outputs<TokenStream>) -> TokenStream {
    let list = |v: &[TokenStream]| quote!([#(#v),*]);
    let lists = |v: Vec<TokenStream>| quote!([#(#v),*]);
    let (forces, torques) = (list(&o.actuator_forces), list(&o.actuator_torques));
    let (strokes, rates, accs) = (list(&o.strokes), list(&o.stroke_rates), list(&o.stroke_accelerations));
    let velocity = lists(o.velocity.iter().map(|a| list(a)).collect());
    let acceleration = lists(o.acceleration.iter().map(|a| list(a)).collect());
    let force = lists(o.force.iter().map(|a| list(a)).collect());
    let position = lists(o.position.iter().map(|a| list(a)).collect());
    let rotation = lists(o.rotation.iter().map(|m| lists(m.iter().map(|r| list(r)).collect())).collect());
    let base = list(&o.base_reaction);
    quote! {
        Solution {
            actuator_forces: #forces,
            actuator_torques: #torques,
            strokes: #strokes,
            stroke_rates: #rates,
            stroke_accelerations: #accs,
            velocity: #velocity,
            acceleration: #acceleration,
            force: #force,
            position: #position,
            rotation: #rotation,
            base_reaction: #base,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Flattening and mapping keep every output in its field, in order.
    #[test]
    fn flattening_and_mapping_keep_the_fields() {
        let o = Outputs {
            actuator_forces: vec![1, 2],
            actuator_torques: vec![3],
            strokes: vec![4, 5],
            stroke_rates: vec![6, 7],
            stroke_accelerations: vec![8, 9],
            velocity: vec![[10, 11, 12, 13, 14, 15]],
            acceleration: vec![[16, 17, 18, 19, 20, 21]],
            force: vec![[22, 23, 24, 25, 26, 27]],
            position: vec![[28, 29, 30]],
            rotation: vec![[[31, 32, 33], [34, 35, 36], [37, 38, 39]]],
            base_reaction: [40, 41, 42, 43, 44, 45],
        };
        assert_eq!(o.iter().copied().collect::<Vec<_>>(), (1..=45).collect::<Vec<_>>());
        let doubled = o.try_map(|x| Ok::<_, ()>(2 * x)).unwrap();
        assert_eq!(doubled.iter().copied().collect::<Vec<_>>(), (1..=45).map(|x| 2 * x).collect::<Vec<_>>());
        assert_eq!(doubled.rotation[0][1], [68, 70, 72]);
        assert_eq!(o.try_map(|&x| if x == 30 { Err(x) } else { Ok(x) }), Err(30));
    }
}
