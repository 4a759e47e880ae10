use super::*;
use crate::dem::pieces::Pieces;

/// Candidates `ab`, with contacts opened for `open` in that order.
fn with_contacts(ab: &[(u32, u32)], open: &[u32]) -> SpherePairs {
    let mut p = SpherePairs {
        ab: ab.to_vec(),
        contact: vec![NO_CONTACT; ab.len()],
        ..SpherePairs::default()
    };
    for &k in open {
        p.open(k);
    }
    p
}

/// A state told apart by its spring's `x`.
fn state(touching: bool, tag: f64) -> ContactState {
    let mut s = if touching {
        ContactState::touching_at(1e-5)
    } else {
        ContactState::default()
    };
    s.ut.x = tag;
    s
}

/// A touching pair that persists keeps its state; a parted one and a gone one are
/// closed; a new one starts without state; pairs are oriented by key.
#[test]
fn rebuild_carries_touching_contacts_only() {
    let mut p = with_contacts(&[(0, 1), (0, 2), (1, 3)], &[0, 1, 2]);
    p.state[0] = state(true, 1.0);
    p.state[1] = state(false, 2.0); // parted
    p.state[2] = state(true, 3.0); // its pair leaves the list
    let mut closed = Vec::new();
    let key = [10u64, 20, 30, 5];
    p.rebuild(vec![(0, 1), (0, 2), (2, 3)], &key, |s, ab| {
        closed.push((s.ut.x, ab))
    });
    assert_eq!(p.ab, vec![(0, 1), (0, 2), (3, 2)]);
    assert_eq!(p.contact, vec![0, NO_CONTACT, NO_CONTACT]);
    assert_eq!(p.state.len(), 1);
    assert_eq!(p.state[0].ut.x, 1.0);
    assert_eq!(p.owner, vec![0]);
    closed.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Each with its spheres (their springs' energy reads the radii).
    assert_eq!(closed, vec![(2.0, (0, 2)), (3.0, (1, 3))]);
}

/// The gather adds every candidate's output without testing for a live contact: in a
/// packing that is settling (contacts opening and parting every step, lists rebuilt),
/// every candidate without a live contact must read zero force at a finite point.
#[test]
fn candidates_without_a_live_contact_read_no_force() {
    let mut w = super::super::lattice_box(5);
    let (mut parted, mut live) = (0, 0);
    for _ in 0..60 {
        w.run(25).unwrap();
        let p = &w.pairs;
        for k in 0..p.len() {
            let c = p.contact[k];
            let is_live = c != NO_CONTACT && p.state[c as usize].touching();
            let out = p.gather_out(k);
            assert!(out.point.iter().all(|x| x.is_finite()));
            if is_live {
                live += 1;
            } else {
                parted += (c != NO_CONTACT) as usize;
                assert_eq!(
                    out.force,
                    nalgebra::Vector3::zeros(),
                    "candidate {k}, contact {c}"
                );
            }
        }
    }
    assert!(
        parted > 0 && live > 0,
        "both cases seen: {parted} parted, {live} live"
    );
}

/// The contact pass's blocks: after a rebuild every contact is in candidate order and
/// each block's piece holds exactly the contacts of its candidates; a contact opened
/// since (appended, out of order) is left to the second pass.
#[test]
fn blocks_hold_their_candidates_contacts() {
    let n = 3 * PAIR_BLOCK + 17;
    let ab: Vec<(u32, u32)> = (0..n as u32).map(|k| (k, k + 1)).collect();
    let key: Vec<u64> = (0..=n as u64).collect();
    let touching: Vec<u32> = (0..n as u32).filter(|k| k % 7 == 3).collect();
    let mut p = with_contacts(&ab, &touching);
    for s in &mut p.state {
        *s = ContactState::touching_at(1e-5);
    }
    p.rebuild(ab.clone(), &key, |_, _| panic!("nothing closes"));
    assert_eq!(p.ordered, touching.len());
    p.open(5); // a pair that starts touching: appended after every block's contacts
    assert_eq!(
        p.ordered,
        touching.len(),
        "an appended contact is not ordered"
    );

    let parts = p.pass_parts();
    let blocks = (
        parts.contact.par_chunks_mut(PAIR_BLOCK),
        Pieces::new(parts.state, parts.bounds),
        Pieces::new(parts.owner, parts.bounds),
        parts.books.par_iter_mut(),
    );
    let owners: Vec<Vec<u32>> = blocks
        .into_par_iter()
        .with_max_len(1)
        .enumerate()
        .map(|(b, (contact, state, owner, _))| {
            assert_eq!(contact.len(), PAIR_BLOCK.min(n - b * PAIR_BLOCK));
            assert_eq!(state.len(), owner.len());
            owner.to_vec()
        })
        .collect();
    assert_eq!(owners.len(), n.div_ceil(PAIR_BLOCK));
    for (b, owners) in owners.iter().enumerate() {
        let expected: Vec<u32> = touching
            .iter()
            .copied()
            .filter(|&k| (k as usize) / PAIR_BLOCK == b)
            .collect();
        assert_eq!(owners, &expected, "block {b}");
    }
    let (_, state, _, owner, books) = p.appended_mut();
    assert_eq!((state.len(), owner, books.len()), (1, &[5][..], 1));
}

#[test]
fn retain_drops_the_pairs_of_removed_spheres() {
    let mut p = with_contacts(&[(0, 1), (0, 2), (1, 2)], &[2, 0]);
    p.state[0].ut.x = 12.0;
    p.state[1].ut.x = 1.0;
    let mut closed = Vec::new();
    // Sphere 1 goes: pairs (0, 1) and (1, 2) with it, and both contacts.
    p.retain(&[true, false, true], &[0, u32::MAX, 1], |s, ab| {
        closed.push((s.ut.x, ab))
    });
    assert_eq!(p.ab, vec![(0, 1)]);
    assert_eq!(p.contact, vec![NO_CONTACT]);
    assert!(p.state.is_empty() && p.owner.is_empty());
    assert_eq!(closed, vec![(12.0, (1, 2)), (1.0, (0, 1))]);
}
