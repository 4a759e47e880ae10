//! A potential-particle model's state as words for a saved world: every listed slot in list
//! order (state, books, warm start, output), the poses and wall positions of the last
//! rebuild, the detection counters and the books of closed slots. Restored as it was, not
//! rebuilt, so the restored world goes on bit for bit.

use super::{PotentialModel, Warm};
use crate::codec::{Reader, Writer};
use crate::dem::contact::ContactOut;
use crate::dem::contact::list::Slot;

type PotentialSlot = Slot<(u32, u32), Option<Warm>>;
use crate::dem::contact::linear::{ContactState, Dissipation, Stiffness};

fn put_slot_common(
    w: &mut Writer,
    state: &ContactState,
    dissipated: &Dissipation,
    warm: &Option<Warm>,
    k: Stiffness,
) {
    state.write(w, state.normal_force(&k, false, f64::NAN));
    dissipated.write(w);
    w.u32(warm.is_some() as u32);
    let warm = warm.unwrap_or(Warm {
        local: nalgebra::Vector3::zeros(),
        lambda_a: 0.0,
    });
    w.vec3(&warm.local);
    w.f64(warm.lambda_a);
}

type Common = (ContactState, Dissipation, Option<Warm>);

fn read_slot_common(r: &mut Reader) -> Result<Common, String> {
    let state = ContactState::read(r)?;
    let dissipated = Dissipation::read(r)?;
    let has_warm = r.u32()? == 1;
    let warm = Warm {
        local: r.vec3()?,
        lambda_a: r.f64()?,
    };
    Ok((state, dissipated, has_warm.then_some(warm)))
}

/// Bytes of one slot's common part, for the reader's count checks.
const COMMON: usize = 8 * 10 + 8 * 2 + 4 + 8 * 4;

impl PotentialModel {
    pub(crate) fn save(&self, w: &mut Writer, k: Stiffness) {
        w.u64(self.pairs.len() as u64);
        for (s, out) in self.pairs.slots.iter().zip(&self.pairs.out) {
            w.u32(s.a);
            w.u32(s.b);
            w.u32(s.key.0);
            w.u32(s.key.1);
            put_slot_common(w, &s.state, &s.dissipated, &s.extra, k);
            out.write(w);
        }
        w.u64(self.walls.len() as u64);
        for (s, out) in self.walls.slots.iter().zip(&self.walls.out) {
            w.u32(s.a);
            w.u32(s.b);
            w.u32(s.key.0);
            w.u32(s.key.1);
            put_slot_common(w, &s.state, &s.dissipated, &s.extra, k);
            w.f64(s.work);
            out.write(w);
        }
        w.u64(self.built.len() as u64);
        for (p, q) in &self.built {
            w.vec3(p);
            w.quat(q);
        }
        w.u64(self.built_walls.len() as u64);
        self.built_walls.iter().for_each(|p| w.vec3(p));
        w.f64(self.skin);
        w.u32(self.stale as u32);
        let st = &self.stats;
        for v in [st.detections, st.iterations, st.failures, st.unresolved] {
            w.u64(v);
        }
        let c = &self.closed;
        for v in [
            c.dissipated.normal,
            c.dissipated.friction,
            c.wall_work,
            c.elastic,
        ] {
            w.f64(v);
        }
    }

    /// Restores [`Self::save`]'s words into this set (built for the same grains), for a
    /// world of `n_bodies` bodies and `n_walls` walls.
    pub(crate) fn restore(
        &mut self,
        r: &mut Reader,
        n_bodies: usize,
        n_walls: usize,
    ) -> Result<(), String> {
        let body = |k: u32| -> Result<u32, String> {
            if (k as usize) < n_bodies {
                Ok(k)
            } else {
                Err(format!("a contact of body {k}; the world has {n_bodies}"))
            }
        };
        let (pairs, pair_out) = read_pairs(r, &body)?;
        let (walls, wall_out) = read_walls(r, &body, n_walls)?;
        let n = r.count(8 * 7)?;
        let built = (0..n)
            .map(|_| Ok((r.vec3()?, r.quat()?)))
            .collect::<Result<_, String>>()?;
        let n = r.count(8 * 3)?;
        let built_walls = (0..n).map(|_| r.vec3()).collect::<Result<_, _>>()?;
        self.skin = r.f64()?;
        self.stale = r.u32()? == 1;
        let st = &mut self.stats;
        for v in [
            &mut st.detections,
            &mut st.iterations,
            &mut st.failures,
            &mut st.unresolved,
        ] {
            *v = r.u64()?;
        }
        let c = &mut self.closed;
        for v in [
            &mut c.dissipated.normal,
            &mut c.dissipated.friction,
            &mut c.wall_work,
            &mut c.elastic,
        ] {
            *v = r.f64()?;
        }
        (self.pairs.slots, self.pairs.out) = (pairs, pair_out);
        (self.walls.slots, self.walls.out) = (walls, wall_out);
        (self.built, self.built_walls) = (built, built_walls);
        self.index_bodies(n_bodies);
        Ok(())
    }
}

/// The pair slots and their outputs.
fn read_pairs(
    r: &mut Reader,
    body: &impl Fn(u32) -> Result<u32, String>,
) -> Result<(Vec<PotentialSlot>, Vec<ContactOut>), String> {
    let n = r.count(4 * 4 + COMMON + 8 * 6)?;
    let (mut pairs, mut pair_out) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        let (a, b) = (body(r.u32()?)?, body(r.u32()?)?);
        let key = (r.u32()?, r.u32()?);
        let (state, dissipated, warm) = read_slot_common(r)?;
        pairs.push(Slot {
            a,
            b,
            key,
            state,
            dissipated,
            work: 0.0,
            extra: warm,
        });
        pair_out.push(ContactOut::read(r)?);
    }
    Ok((pairs, pair_out))
}

/// The wall slots and their outputs (each naming a wall of the `n_walls`).
fn read_walls(
    r: &mut Reader,
    body: &impl Fn(u32) -> Result<u32, String>,
    n_walls: usize,
) -> Result<(Vec<PotentialSlot>, Vec<ContactOut>), String> {
    let n = r.count(4 * 4 + COMMON + 8 + 8 * 6)?;
    let (mut walls, mut wall_out) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        let b = body(r.u32()?)?;
        let wall = r.u32()?;
        if wall as usize >= n_walls {
            return Err(format!(
                "a contact with wall {wall}; the world has {n_walls}"
            ));
        }
        let key = (r.u32()?, r.u32()?);
        let (state, dissipated, warm) = read_slot_common(r)?;
        walls.push(Slot {
            a: b,
            b: wall,
            key,
            state,
            dissipated,
            work: r.f64()?,
            extra: warm,
        });
        wall_out.push(ContactOut::read(r)?);
    }
    Ok((walls, wall_out))
}
