//! Coordination numbers (docs/physics.md#coordination-number).

use super::error::MeasureError;
use super::snapshot::{Other, Snapshot};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// Coordination numbers of a state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Coordination {
    /// `2 N_c / N_p` over grain–grain sphere contacts (two sphere pairs between one grain
    /// pair count two).
    pub z: f64,
    /// `2 N_pairs / N_p`, each touching pair of grains once.
    pub z_pairs: f64,
    /// `2 N_c' / N_p'` over the non-rattlers and the contacts between two of them; `None`
    /// when every grain is a rattler.
    pub z_no_rattlers: Option<f64>,
    /// Grains touching fewer than two distinct neighbours (grains or walls).
    pub rattlers: usize,
    pub particles: usize,
    pub contacts: usize,
}

/// The grains that touch fewer than two distinct neighbours (grains or walls).
pub fn rattlers(snapshot: &Snapshot) -> Vec<bool> {
    // A neighbour as an orderable key: (0, grain index) or (1, wall id).
    let key = |o: Other| match o {
        Other::Body(b) => (0u8, b),
        Other::Wall(w) => (1u8, w as usize),
    };
    let mut neighbours: Vec<BTreeSet<(u8, usize)>> = vec![BTreeSet::new(); snapshot.bodies.len()];
    for c in &snapshot.contacts {
        neighbours[c.a].insert(key(c.b));
        if let Other::Body(b) = c.b {
            neighbours[b].insert(key(Other::Body(c.a)));
        }
    }
    neighbours.iter().map(|n| n.len() < 2).collect()
}

pub fn coordination(snapshot: &Snapshot) -> Result<Coordination, MeasureError> {
    let n_p = snapshot.bodies.len();
    if n_p == 0 {
        return Err(MeasureError::NoParticles);
    }
    let grain_pairs: Vec<(usize, usize)> = snapshot
        .contacts
        .iter()
        .filter_map(|c| match c.b {
            Other::Body(b) if b != c.a => Some((c.a.min(b), c.a.max(b))),
            _ => None,
        })
        .collect();
    let distinct: BTreeSet<(usize, usize)> = grain_pairs.iter().copied().collect();
    let rattler = rattlers(snapshot);
    let n_rattlers = rattler.iter().filter(|r| **r).count();
    let kept = n_p - n_rattlers;
    let kept_contacts = grain_pairs
        .iter()
        .filter(|(a, b)| !rattler[*a] && !rattler[*b])
        .count();
    Ok(Coordination {
        z: 2.0 * grain_pairs.len() as f64 / n_p as f64,
        z_pairs: 2.0 * distinct.len() as f64 / n_p as f64,
        z_no_rattlers: (kept > 0).then(|| 2.0 * kept_contacts as f64 / kept as f64),
        rattlers: n_rattlers,
        particles: n_p,
        contacts: grain_pairs.len(),
    })
}
