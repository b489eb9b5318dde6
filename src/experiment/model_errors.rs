//! The model errors applied to the user's linkage description: the real
//! mechanism (the description plus the unmodelled forces) and the model
//! with errors (gravity, initial state, bar masses, lengths and inertias).
//! A value pushed out of range is reported at the `modelErrors` field that
//! moved it there (docs/ALGORITHMS.md, "The three-simulation method").

use crate::error::Problems;
use crate::experiment::scenario::ModelErrors;
use crate::model::linkage::{Linkage, LinkageDescription, Ranged};

/// The real mechanism: the description plus the unmodelled forces.
/// Values out of range are reported at the `modelErrors` field that moved
/// them there.
pub fn truth_description(
    d: &LinkageDescription,
    e: &ModelErrors,
    p: &mut Problems,
) -> LinkageDescription {
    let mut t = d.clone();
    for (i, dof) in t.dofs.iter_mut().enumerate() {
        dof.damping += e.damping;
        dof.torque += e.torque;
        let whose = "real mechanism's";
        blame(
            p,
            "modelErrors.damping",
            whose,
            Ranged::Damping,
            format!("dofs[{i}].damping"),
            dof.damping,
        );
        blame(
            p,
            "modelErrors.torque",
            whose,
            Ranged::Torque,
            format!("dofs[{i}].torque"),
            dof.torque,
        );
    }
    t
}

/// Checks `value` of the description's field `field`; a problem is pushed
/// at the scenario field `path` that changed it (once per path: a value out
/// of range on its own already says it all).
fn blame(p: &mut Problems, path: &str, whose: &str, rule: Ranged, field: String, value: f64) {
    let mut q = Problems::default();
    rule.check(&mut q, field, value);
    for f in q.0 {
        if !p.0.iter().any(|x| x.path == path) {
            p.push(
                path,
                format!("makes the {whose} {} invalid: {}", f.path, f.message),
            );
        }
    }
}

/// The model with errors: gravity, initial angles and velocities, bar
/// masses and lengths (the unmodelled forces are left out).
pub fn model_description(
    d: &LinkageDescription,
    truth: &Linkage,
    e: &ModelErrors,
    p: &mut Problems,
) -> LinkageDescription {
    let whose = "model's";
    let mut m = d.clone();
    m.gravity[1] += e.gravity;
    blame(
        p,
        "modelErrors.gravity",
        whose,
        Ranged::Gravity,
        "gravity[1]".into(),
        m.gravity[1],
    );
    for (k, dof) in m.dofs.iter_mut().enumerate() {
        let angle = truth.initial_angles[k] + e.initial_angle;
        // A slider DOF's start is a displacement (m), in the DOF's unit.
        if dof.slider.is_some() {
            dof.position = Some(angle);
        } else {
            dof.angle = Some(angle);
        }
        dof.velocity += e.initial_velocity;
        blame(
            p,
            "modelErrors.initialAngle",
            whose,
            Ranged::Angle,
            format!("dofs[{k}].angle"),
            angle,
        );
        blame(
            p,
            "modelErrors.initialVelocity",
            whose,
            Ranged::Velocity,
            format!("dofs[{k}].velocity"),
            dof.velocity,
        );
    }
    let inertia_scale = scale_bars(&mut m, truth, e, p);
    reshape_bodies(&mut m, truth, e, p, &inertia_scale);
    m
}

/// The `modelErrors.bars` entries applied to the model's bars and bodies:
/// masses and inertia factors compound over the entries naming a bar or
/// body, the last length holds; a problem is the last entry's. Returns the
/// product of the inertiaScale entries per bar or body.
fn scale_bars(
    m: &mut LinkageDescription,
    truth: &Linkage,
    e: &ModelErrors,
    p: &mut Problems,
) -> Vec<f64> {
    let whose = "model's";
    let nb = m.bars.len();
    let mut inertia_scale = vec![1.0; truth.bars.len()];
    for (j, b) in e.bars.iter().enumerate() {
        let Some(i) = truth.bar_index(&b.bar) else {
            continue;
        };
        let length = truth.bars[i].length * b.length_scale;
        let last = !e.bars[j + 1..].iter().any(|later| later.bar == b.bar);
        let (mass, field) = if i < nb {
            let bar = &mut m.bars[i];
            bar.mass *= b.mass_scale;
            bar.length = Some(length);
            if b.inertia_scale != 1.0 {
                p.push(
                    format!("modelErrors.bars[{j}].inertiaScale"),
                    format!("\"{}\" is a bar, its inertia m l^2 / 12: describe it as a body to change its inertia alone", b.bar),
                );
            }
            (bar.mass, format!("bars[{i}]"))
        } else {
            let body = &mut m.bodies[i - nb];
            body.mass *= b.mass_scale;
            body.length = Some(length);
            inertia_scale[i] *= b.inertia_scale;
            (body.mass, format!("bodies[{}]", i - nb))
        };
        if last {
            let path = |field: &str| format!("modelErrors.bars[{j}].{field}");
            let (mass_path, length_path) = (path("massScale"), path("lengthScale"));
            blame(
                p,
                &mass_path,
                whose,
                Ranged::Mass,
                format!("{field}.mass"),
                mass,
            );
            blame(
                p,
                &length_path,
                whose,
                Ranged::Length,
                format!("{field}.length"),
                length,
            );
        }
    }
    inertia_scale
}

/// A body keeps its shape: its centre scales with its length, and its
/// inertia with the mass, the length squared and the inertia factor
/// (left to the defaults where those come from the outline and nothing
/// but the mass and length changed).
fn reshape_bodies(
    m: &mut LinkageDescription,
    truth: &Linkage,
    e: &ModelErrors,
    p: &mut Problems,
    inertia_scale: &[f64],
) {
    let whose = "model's";
    let nb = m.bars.len();
    for (k, body) in m.bodies.iter_mut().enumerate() {
        let (t, i) = (&truth.bars[nb + k], nb + k);
        let s = body.length.map_or(1.0, |l| l / t.length);
        if let Some(c) = &mut body.centre {
            *c = [c[0] * s, c[1] * s];
        }
        if body.inertia.is_some() || inertia_scale[i] != 1.0 {
            let inertia = t.inertia * (body.mass / t.mass) * s * s * inertia_scale[i];
            body.inertia = Some(inertia);
            let j = e.bars.iter().rposition(|b| b.bar == t.name).unwrap_or(0);
            blame(
                p,
                &format!("modelErrors.bars[{j}].inertiaScale"),
                whose,
                Ranged::Inertia,
                format!("bodies[{k}].inertia"),
                inertia,
            );
        }
    }
}
