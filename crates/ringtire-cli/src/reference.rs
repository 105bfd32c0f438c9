//! Reference numbers the CLI compares against, shared with its tests (included by path there).

/// MODEL.md §7.1: Eq. 39 at 0.8 MPa (f_n1, f_n2) for n = 0..=8, the independent reference.
pub const EQ39_GL073A_0P8MPA: [(f64, f64); 9] = [
    (35.26, 160.37),
    (54.61, 170.59),
    (63.98, 180.01),
    (77.82, 184.87),
    (94.06, 189.18),
    (110.60, 194.68),
    (126.10, 202.53),
    (139.67, 213.67),
    (151.11, 228.44),
];
