//! The recorder's reduced quantities (the contact force, the position quantities, the
//! vehicles'): where each one's reducer lives, and the reductions of a history kept at every
//! step, taken from it at the hand-over.
//!
//! Decisions:
//! - A quantity whose history is kept at every step (`outputs.history_every = 1`, the history
//!   asked for) is not reduced on the step: its reducer folds the history's rows when they
//!   are handed over (the end of the run, a streamed run's chunk, so before a checkpoint).
//!   The same values in the same order through the same rule ([`Extremes::fold_rows`]), so
//!   the same bits by construction; a step then only writes the row. The others (reductions
//!   only, decimated histories) are reduced online, all of them in one reducer row a step.
//! - A quantity with no channels (no recorded wheel, a vehicle without DOFs) keeps an empty
//!   reducer of its own; the recorder's checkpoint state is written as one reducer per
//!   quantity in the table order, as before the quantities shared one.

use super::Recorder;
use crate::observe::Extremes;

/// What a reduced quantity is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Source {
    /// The contact force of the recorded wheels.
    Wheels,
    /// Quantity `q` of [`super::POSITION_QUANTITIES`] at every output position.
    Position(usize),
    /// Quantity `q` (displacement, velocity, acceleration) of the `k`-th recorded vehicle.
    Vehicle(usize, usize),
}

/// One reduced quantity.
#[derive(Debug, Clone)]
pub(super) struct Group {
    pub source: Source,
    pub n: usize,
    /// Its first channel in the online reducer row, or `None`: reduced by `own`, from its
    /// history (or without channels).
    pub online: Option<usize>,
    pub own: Extremes,
}

impl Recorder<'_> {
    fn group(&self, source: Source) -> Option<&Group> {
        self.groups.iter().find(|g| g.source == source)
    }

    /// The reducer of `source` (`None`: not reduced).
    pub(super) fn reducer(&self, source: Source) -> Option<Extremes> {
        let g = self.group(source)?;
        Some(match g.online {
            Some(off) => self.online.channels(off..off + g.n),
            None => g.own.clone(),
        })
    }

    /// The reducer of `source`, or no channels when it is not reduced (the checkpoint form).
    pub(super) fn reducer_or_empty(&self, source: Source) -> Extremes {
        self.reducer(source).unwrap_or_else(|| Extremes::new(0))
    }

    /// Overwrite the reducer of `source` (a checkpoint's); `e` must have its channels.
    pub(super) fn set_reducer(&mut self, source: Source, e: &Extremes) {
        if let Some(i) = self.groups.iter().position(|g| g.source == source) {
            match self.groups[i].online {
                Some(off) => self.online.set_channels(off, e),
                None => self.groups[i].own = e.clone(),
            }
        }
    }

    /// Fold the history rows written since the last hand-over into the reducers of the
    /// quantities reduced from their histories (before the rows are handed over).
    pub(super) fn fold_histories(&mut self) {
        let rows = self.rows;
        let o = &self.out;
        let times = &o.time[..rows.min(o.time.len())];
        for g in self.groups.iter_mut().filter(|g| g.online.is_none() && g.n > 0) {
            let h = match g.source {
                Source::Wheels => &o.contact_force,
                Source::Position(q) => match q {
                    0 => &o.displacement,
                    1 => &o.velocity,
                    2 => &o.acceleration,
                    3 => &o.bending_moment,
                    4 => &o.static_displacement,
                    _ => &o.static_bending_moment,
                },
                Source::Vehicle(k, q) => {
                    let v = &o.vehicles[self.req.vehicles[k]];
                    [&v.displacement, &v.velocity, &v.acceleration][q]
                }
            };
            g.own.fold_rows(times, &h[..times.len() * g.n]);
        }
    }
}
