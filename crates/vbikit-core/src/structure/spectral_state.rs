//! Checkpoints of the spectral structure step (`spectral_carrier.rs`): the modal state, its
//! predictors and each wheel's tracked element values; split from that file for its length.

use super::{SpectralCarrier, R};
use crate::checkpoint::RunState;
use crate::error::Result;

impl RunState for SpectralCarrier<'_> {
    /// The modal state and its predictors, and each wheel's tracked element values.
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.tag(b"SPEC");
        // (The modal buffer's first five vectors, in the order of the checkpoint format.)
        for v in 0..5 {
            w.f64s(self.vector(v));
        }
        w.bool(self.convective);
        w.usize(self.wheels.len());
        for wh in &self.wheels {
            w.bool(wh.tracked);
            w.usize(wh.key_len);
            w.usizes(&wh.key);
            for v in [&wh.y, &wh.v, &wh.a] {
                w.f64s(v);
            }
        }
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> Result<()> {
        r.tag(b"SPEC")?;
        let names = ["modal q", "modal q'", "modal q''", "modal predictor", "modal predictor'"];
        for (name, v) in names.into_iter().zip(self.vectors_mut()) {
            r.f64s_into(name, v)?;
        }
        self.qdd_sq = crate::linalg::lanes::dot(self.acceleration(), self.acceleration());
        self.convective = r.bool()?;
        r.len_of("spectral wheels", self.wheels.len())?;
        let n = self.modes.n();
        // The predictors are formed again from the state by the next `predict` (the same
        // operations as the closing pass that formed them).
        self.predicted = false;
        self.fc.fill(0.0);
        for (wh, on) in self.wheels.iter_mut().zip(&mut self.on) {
            (wh.x0_ready, wh.checked_element) = (false, usize::MAX);
            wh.shape.len = 0;
            wh.tracked = r.bool()?;
            // A tracked wheel was on the deck: it leaves properly if it is no longer.
            *on = wh.tracked;
            wh.key_len = r.usize()?;
            r.usizes_into("wheel element DOFs", &mut wh.key)?;
            if wh.key_len > R || wh.key.iter().any(|&i| i >= n.max(1)) {
                return Err(crate::checkpoint::resume_error(wh.key_len, "corrupt checkpoint: a wheel's element DOFs are beyond the deck's"));
            }
            r.f64s_into("wheel y", &mut wh.y)?;
            r.f64s_into("wheel y'", &mut wh.v)?;
            r.f64s_into("wheel y''", &mut wh.a)?;
        }
        Ok(())
    }
}
