//! The measured rows as the diagnosis sees them: labelled structural rows (family 1 or 2) and
//! extras (labelled family-0 rows, then the unassigned rows), and what the causes may look at.

use crate::causes::DataSummary;
use crate::error::DiagnoseError;
use crate::model::TireModel;
use crate::table::{Direction, Family, Measured, ModalRow, UnassignedRow, same};

/// The rows of one diagnosis.
#[derive(Clone)]
pub(super) struct Rows {
    /// Index in `measured.rows` of every structural row.
    pub struct_index: Vec<usize>,
    /// The labelled structural rows (family 1 or 2), in table order.
    pub structural: Vec<ModalRow>,
    /// Extras: the labelled family-0 rows (wheel, cavity), then the unassigned rows.
    pub extras: Vec<UnassignedRow>,
    pub data: DataSummary,
}

impl Rows {
    pub fn split(measured: &Measured) -> Rows {
        let struct_index: Vec<usize> = (0..measured.rows.len())
            .filter(|&i| measured.rows[i].family != Family::Other)
            .collect();
        let extras: Vec<UnassignedRow> = measured
            .rows
            .iter()
            .filter(|r| r.family == Family::Other)
            .map(UnassignedRow::from)
            .chain(measured.unassigned.iter().cloned())
            .map(|mut x| {
                if x.speed_mps == 0.0 {
                    x.direction = Direction::Standing;
                }
                x
            })
            .collect();
        Rows::from_index(measured, struct_index, extras)
    }

    /// The same rows without the structural rows at `measured_rows` (indices into `measured.rows`).
    pub fn without(&self, measured: &Measured, measured_rows: &[usize]) -> Rows {
        let mut struct_index = self.struct_index.clone();
        struct_index.retain(|i| !measured_rows.contains(i));
        Rows::from_index(measured, struct_index, self.extras.clone())
    }

    fn from_index(
        measured: &Measured,
        struct_index: Vec<usize>,
        extras: Vec<UnassignedRow>,
    ) -> Rows {
        let structural: Vec<ModalRow> = struct_index
            .iter()
            .map(|&i| standing(measured.rows[i].clone()))
            .collect();
        let data = summarize(&structural, &extras);
        Rows {
            struct_index,
            structural,
            extras,
            data,
        }
    }

    /// `base` with every harmonic up to the highest measured one (validated ≤ MAX_HARMONIC by
    /// `Measured::validate`).
    pub fn model_for(&self, base: &TireModel) -> TireModel {
        let mut base = base.clone();
        base.harmonics = self
            .data
            .max_n
            .max(self.extras.iter().filter_map(|x| x.n()).max().unwrap_or(0))
            .max(1);
        base
    }

    /// Errors unless there are enough structural rows to fit `params` baseline parameters and
    /// still hold data out (4 more than parameters).
    pub fn check_enough(&self, params: usize) -> Result<(), DiagnoseError> {
        let (rows, p) = (self.structural.len(), params);
        if rows < 2 {
            return Err(DiagnoseError::TooLittleData(format!(
                "{rows} structural mode(s) (family 1 or 2) measured; the baseline alone has {p} free parameters, so at least {} modes are needed",
                p + 4
            )));
        }
        if rows < p + 4 {
            return Err(DiagnoseError::TooLittleData(format!(
                "{rows} structural modes at {} pressure(s) for {p} free baseline parameters; need at least {} modes (e.g. n = 1..8 of both families at one pressure) to fit and still hold data out",
                self.data.pressures,
                p + 4
            )));
        }
        Ok(())
    }
}

fn summarize(rows: &[ModalRow], extras: &[UnassignedRow]) -> DataSummary {
    let has_doublets = rows.iter().enumerate().any(|(i, a)| {
        rows.iter().enumerate().any(|(j, b)| {
            j != i
                && same(a.pressure_pa, b.pressure_pa)
                && same(a.speed_mps, b.speed_mps)
                && (a.n, a.family, a.direction) == (b.n, b.family, b.direction)
        })
    });
    // An extra that is not labelled family 0 and lies next to a labelled row of its order may
    // be the other member of a split pair.
    let doublet_extra = extras.iter().any(|x| {
        x.family != Some(Family::Other)
            && rows.iter().any(|r| {
                same(r.pressure_pa, x.pressure_pa)
                    && same(r.speed_mps, x.speed_mps)
                    && x.n().is_none_or(|n| n == r.n)
                    && x.family.is_none_or(|f| f == r.family)
                    && ((r.freq_hz - x.freq_hz) / x.freq_hz).abs() < crate::fitting::EXTRA_WINDOW
            })
    });
    DataSummary {
        pressures: distinct_pressures(rows).len(),
        rows: rows.len(),
        has_doublets: has_doublets || doublet_extra,
        // An extra at n = 0 (or of unknown n) may be the wheel's torsion mode.
        has_n0: rows.iter().any(|r| r.n == 0)
            || extras.iter().any(|x| x.n().is_none_or(|n| n == 0)),
        has_n1: rows.iter().any(|r| r.n == 1),
        max_n: rows.iter().map(|r| r.n).max().unwrap_or(0),
    }
}

/// Rows at speed 0 labelled forward or backward (direction ±1), structural or not. A standing
/// tyre's forward and backward waves are the two members of one degenerate doublet (the model
/// predicts them as direction 0), so such rows are compared as direction 0.
pub(super) fn travelling_at_rest(measured: &Measured) -> usize {
    measured
        .rows
        .iter()
        .map(|r| (r.speed_mps, r.direction))
        .chain(
            measured
                .unassigned
                .iter()
                .map(|x| (x.speed_mps, x.direction)),
        )
        .filter(|&(v, d)| v == 0.0 && d != Direction::Standing)
        .count()
}

/// `r` with direction 0 at speed 0 (see [`travelling_at_rest`]).
fn standing(mut r: ModalRow) -> ModalRow {
    if r.speed_mps == 0.0 {
        r.direction = Direction::Standing;
    }
    r
}

/// Distinct pressures of `rows` [Pa], ascending.
pub(super) fn distinct_pressures(rows: &[ModalRow]) -> Vec<f64> {
    let mut ps: Vec<f64> = Vec::new();
    for r in rows {
        if !ps.iter().any(|&p| same(p, r.pressure_pa)) {
            ps.push(r.pressure_pa);
        }
    }
    ps.sort_by(f64::total_cmp);
    ps
}
