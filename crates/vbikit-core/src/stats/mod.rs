//! Statistics of responses: dynamic amplification.
