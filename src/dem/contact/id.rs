//! A contact's name in the kernel's reports: which store holds it and where.

/// A contact, by its kind and its index in that kind's store (a candidate of the sphere
/// pairs, a slot of the others). Ordered by kind, then index: of two contacts with the same
/// overlap the report names the first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum ContactId {
    SpherePair(u32),
    SphereWall(u32),
    PotentialPair(u32),
    PotentialWall(u32),
}

/// The largest overlap of a pass, as a fraction of the smaller radius, and where it is.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Worst {
    pub ratio: f64,
    pub at: ContactId,
}

impl Worst {
    /// Nothing touching yet: the identity of [`Self::max`] for a pass over `at`'s kind.
    pub fn none(at: ContactId) -> Self {
        Self { ratio: 0.0, at }
    }

    /// The larger overlap; of two equal ones, the first contact.
    #[inline]
    pub fn max(self, o: Self) -> Self {
        if o.ratio > self.ratio || (o.ratio == self.ratio && o.at < self.at) {
            o
        } else {
            self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_larger_overlap_wins_and_a_tie_names_the_first_contact() {
        let a = Worst {
            ratio: 0.1,
            at: ContactId::SphereWall(3),
        };
        let b = Worst {
            ratio: 0.2,
            at: ContactId::SpherePair(9),
        };
        assert_eq!(a.max(b).at, ContactId::SpherePair(9));
        assert_eq!(b.max(a).at, ContactId::SpherePair(9));
        let c = Worst {
            ratio: 0.1,
            at: ContactId::SpherePair(7),
        };
        assert_eq!(a.max(c).at, ContactId::SpherePair(7));
        assert_eq!(c.max(a).at, ContactId::SpherePair(7));
        assert_eq!(Worst::none(ContactId::PotentialPair(0)).max(a).at, a.at);
    }
}
