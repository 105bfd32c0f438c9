//! Time-series CSV `time_s,force_N,<ch>...` (+ sidecar) and the H1 estimator with averaging.
//!
//! H1 = S_fx/S_ff with Welch averaging over segments (Hann or rectangular window, overlap),
//! coherence γ² = |S_fx|²/(S_ff S_xx). One rectangular segment over the whole record is the
//! "straight" FRF of a single impact (its inverse FFT is the impulse response).
//! The response columns carry displacement (receptance), velocity (mobility) or acceleration
//! (accelerance) as the sidecar's `quantity` says.

use super::csv::{channel_meta, check_uniform_step, check_width, num, read_with_sidecar};
use super::records::records;
use super::sidecar::Sidecar;
use crate::error::ReadError;
use crate::frf::FrfSet;
use num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;
use std::path::Path;

/// A time series: force and responses on a uniform time step.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    pub dt: f64,
    pub force: Vec<f64>,
    pub names: Vec<String>,
    pub responses: Vec<Vec<f64>>,
    /// Channel metadata (from the sidecar).
    pub meta: Vec<crate::frf::ChannelMeta>,
}

/// Window of the H1 segments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Window {
    Rect,
    Hann,
}

/// H1 settings.
#[derive(Debug, Clone, PartialEq)]
pub struct H1Options {
    /// Samples per segment (0 = the whole record, one segment).
    pub segment: usize,
    /// Overlap fraction 0..0.9.
    pub overlap: f64,
    pub window: Window,
}

impl Default for H1Options {
    fn default() -> Self {
        Self {
            segment: 0,
            overlap: 0.5,
            window: Window::Hann,
        }
    }
}

/// Parses a time-series CSV with its sidecar.
pub fn parse_timeseries_csv(text: &str, file: &str, sc: &Sidecar) -> Result<TimeSeries, ReadError> {
    let recs = records(text, file)?;
    let Some((head, rows)) = recs.split_first() else {
        return Err(ReadError::parse(file, 0, "header", "no header line"));
    };
    if head.len() < 3 || head.get(0) != "time_s" || head.get(1) != "force_N" {
        return Err(ReadError::parse(
            file,
            head.line,
            "header",
            "expected `time_s,force_N,<channel>...`",
        ));
    }
    let nm: Vec<String> = head.fields.iter().skip(2).map(str::to_string).collect();
    let (mut t, mut force) = (
        Vec::with_capacity(rows.len()),
        Vec::with_capacity(rows.len()),
    );
    let mut resp: Vec<Vec<f64>> = vec![Vec::with_capacity(rows.len()); nm.len()];
    for row in rows {
        let ln = row.line;
        check_width(row, file, 2 + nm.len())?;
        let tv = num(file, ln, "time_s", row.get(0))?;
        check_uniform_step(file, ln, "time_s", tv, &t, "s", 0.0)?;
        t.push(tv);
        force.push(num(file, ln, "force_N", row.get(1))?);
        for (c, name) in nm.iter().enumerate() {
            resp[c].push(num(file, ln, name, row.get(2 + c))?);
        }
    }
    let hl = head.line;
    if t.len() < 8 {
        return Err(ReadError::parse(
            file,
            hl,
            "rows",
            format!("{} samples, need at least 8", t.len()),
        ));
    }
    let meta = nm
        .iter()
        .map(|n| channel_meta(sc, n, file, hl))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(TimeSeries {
        dt: t[1] - t[0],
        force,
        names: nm,
        responses: resp,
        meta,
    })
}

/// Reads a time-series CSV and its sidecar.
pub fn read_timeseries_csv(path: &Path) -> Result<TimeSeries, ReadError> {
    let (file, text, sc) = read_with_sidecar(path)?;
    parse_timeseries_csv(&text, &file, &sc)
}

/// H1 FRFs (lines 0..=seg/2, Δf = 1/(seg·dt)) and the coherence of every channel.
pub fn h1(ts: &TimeSeries, opts: &H1Options) -> Result<(FrfSet, Vec<Vec<f64>>), String> {
    let n = ts.force.len();
    let seg = if opts.segment == 0 {
        n
    } else {
        opts.segment.min(n)
    };
    if seg < 8 {
        return Err(format!("H1: segment of {seg} samples, need at least 8"));
    }
    let step = ((seg as f64) * (1.0 - opts.overlap.clamp(0.0, 0.9)))
        .round()
        .max(1.0) as usize;
    let win: Vec<f64> = (0..seg)
        .map(|k| match opts.window {
            Window::Rect => 1.0,
            Window::Hann => 0.5 - 0.5 * (2.0 * PI * k as f64 / seg as f64).cos(),
        })
        .collect();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(seg);
    let nl = seg / 2 + 1;
    let nc = ts.responses.len();
    let mut sff = vec![0.0; nl];
    let mut sfx = vec![vec![Complex64::new(0.0, 0.0); nl]; nc];
    let mut sxx = vec![vec![0.0; nl]; nc];
    let spectrum = |x: &[f64], start: usize| -> Vec<Complex64> {
        let mut b: Vec<Complex64> = (0..seg)
            .map(|k| Complex64::new(x[start + k] * win[k], 0.0))
            .collect();
        fft.process(&mut b);
        b.truncate(nl);
        b
    };
    let mut start = 0;
    let mut count = 0;
    while start + seg <= n {
        let f = spectrum(&ts.force, start);
        for k in 0..nl {
            sff[k] += f[k].norm_sqr();
        }
        for c in 0..nc {
            let x = spectrum(&ts.responses[c], start);
            for k in 0..nl {
                sfx[c][k] += f[k].conj() * x[k];
                sxx[c][k] += x[k].norm_sqr();
            }
        }
        count += 1;
        start += step;
    }
    if count == 0 {
        return Err("H1: no complete segment".into());
    }
    let df = 1.0 / (seg as f64 * ts.dt);
    let mut data = Vec::with_capacity(nc);
    let mut coh = Vec::with_capacity(nc);
    for c in 0..nc {
        data.push(
            (0..nl)
                .map(|k| {
                    if sff[k] > 0.0 {
                        sfx[c][k] / sff[k]
                    } else {
                        Complex64::new(0.0, 0.0)
                    }
                })
                .collect(),
        );
        coh.push(
            (0..nl)
                .map(|k| {
                    let d = sff[k] * sxx[c][k];
                    if d > 0.0 {
                        sfx[c][k].norm_sqr() / d
                    } else {
                        0.0
                    }
                })
                .collect(),
        );
    }
    Ok((
        FrfSet {
            freq_hz: (0..nl).map(|k| k as f64 * df).collect(),
            channels: ts.meta.clone(),
            data,
        },
        coh,
    ))
}
