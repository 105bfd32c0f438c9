//! `.fmu` packaging: a zip with `modelDescription.xml`, `binaries/<platform>/RingTire.<ext>`,
//! `resources/` (default tire TOML, cleat road profile) and `documentation/index.html`.

use crate::description::MODEL_IDENTIFIER;
use crate::instance::{GUID, MODEL_DESCRIPTION};
use crate::variables::{
    Causality, DEFAULT_ROAD_FILE, DEFAULT_TIRE_FILE, Start, VarType, Variability, variables,
};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Packaging errors name the file.
#[derive(Debug)]
pub enum PackError {
    Io { path: PathBuf, message: String },
    Zip { message: String },
}

impl std::fmt::Display for PackError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PackError::Io { path, message } => write!(f, "{}: {message}", path.display()),
            PackError::Zip { message } => write!(f, "zip: {message}"),
        }
    }
}

impl std::error::Error for PackError {}

/// The cleat road profile shipped as `resources/cleat.csv` (owned by ringtire-sim).
pub fn default_road_profile_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../ringtire-sim/data/cleat_10x20mm.csv")
}

/// The cleat profile shipped in the FMU, embedded at build time.
pub const CLEAT_CSV: &[u8] = include_bytes!("../../ringtire-sim/data/cleat_10x20mm.csv");

/// FMI 2.0 platform folder of this build (§2.4: linux64, win64, darwin64).
pub fn platform_dir() -> &'static str {
    if cfg!(target_os = "windows") {
        "win64"
    } else if cfg!(target_os = "macos") {
        "darwin64"
    } else {
        "linux64"
    }
}

fn lib_ext() -> &'static str {
    if cfg!(target_os = "windows") {
        "dll"
    } else if cfg!(target_os = "macos") {
        "dylib"
    } else {
        "so"
    }
}

/// Write `out_path` (a `.fmu`) from the built shared library `so_path`.
pub fn pack_fmu(so_path: &Path, out_path: &Path) -> Result<(), PackError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |e: std::io::Error| PackError::Io {
            path: path.clone(),
            message: e.to_string(),
        }
    };
    let so = std::fs::read(so_path).map_err(io(so_path))?;
    // Embedded at compile time, so the packer works from any directory.
    let road = CLEAT_CSV.to_vec();
    let tire = ringtire::params::TireParams::gl073a().to_toml_string();
    if let Some(dir) = out_path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let file = std::fs::File::create(out_path).map_err(io(out_path))?;
    let mut z = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let zerr = |e: zip::result::ZipError| PackError::Zip {
        message: e.to_string(),
    };
    let entries: Vec<(String, Vec<u8>)> = vec![
        (
            "modelDescription.xml".into(),
            MODEL_DESCRIPTION.as_bytes().to_vec(),
        ),
        (
            format!(
                "binaries/{}/{MODEL_IDENTIFIER}.{}",
                platform_dir(),
                lib_ext()
            ),
            so,
        ),
        (format!("resources/{DEFAULT_TIRE_FILE}"), tire.into_bytes()),
        (format!("resources/{DEFAULT_ROAD_FILE}"), road),
        (
            "documentation/index.html".into(),
            documentation_html().into_bytes(),
        ),
    ];
    for (name, data) in entries {
        z.start_file(name.as_str(), opts).map_err(zerr)?;
        z.write_all(&data).map_err(io(out_path))?;
    }
    z.finish().map_err(zerr)?;
    Ok(())
}

fn esc(s: &str) -> String {
    crate::description::xml_escape(s)
}

/// `documentation/index.html`: equations, coupling conventions, validity limits and the variable
/// table rendered from the same rows as the model description.
pub fn documentation_html() -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>RingTire FMU</title>\n");
    h.push_str("<style>body{font-family:sans-serif;max-width:70em;margin:auto}td,th{border:1px solid #ccc;padding:2px 6px;font-size:90%}table{border-collapse:collapse}pre{background:#f4f4f4;padding:6px}</style></head><body>\n");
    h.push_str("<h1>RingTire: flexible ring on an elastic continuous sidewall ring (FMI 2.0 Co-Simulation)</h1>\n");
    h.push_str(&format!("<p>GUID <code>{}</code>. Model: Appl. Sci. 2018, 8, 2064, planar in-plane vibration of a heavy-load radial tire, with the errata of the project's docs/MODEL.md applied.</p>\n", esc(GUID)));
    h.push_str(r#"<h2>Equations</h2>
<p>Belt ring (radius R, u<sub>r</sub>, u<sub>&theta;</sub>), sidewall ring (radius R<sub>s</sub>, u<sub>sr</sub>, u<sub>s&theta;</sub>) and wheel (x*, y*, &gamma;), rotating frame, material angle &theta;, fixed-frame angle &phi; = &theta; + &Omega;t (Eq. 2). Corrected Eq. 17 (belt, per unit length; &sigma;<sub>0</sub>A = &rho;A&Omega;&sup2;R&sup2; + pbR, Eq. 8):</p>
<pre>
EI/R^4 (u_r'''' - u_t''') + (EA + chi s0A)/R^2 (u_r + u_t') + s0A/R^2 (u_t' - u_r'') - (p b/R)(u_r + u_t')
  + k_sr1 (L1/R)(u_r - u_sr) + rhoA (u_r.. - 2 Omega u_t. - Omega^2 u_r) = q_r                (17a)
EI/R^4 (u_r''' - u_t'') - (EA + chi s0A)/R^2 (u_r' + u_t'') + s0A/R^2 (u_t - u_r') + (p b/R)(u_r' - u_t)
  + k_st1 (L1/R)(u_t - u_st) + rhoA (u_t.. + 2 Omega u_r. - Omega^2 u_t) = q_t                (17b)
(17c,d): sidewall ring with E_sI_s, m_s, springs k_sr1/k_st1 to the belt and k_sr2/k_st2 to the wheel
(17e-g): m_w (x*.. - 2 Omega y*. - Omega^2 x*) + pi L2 (k_sr2 + k_st2) x* - L2 Int(...) = F_wx, ...
Sidewall pressure law (Eq. 47): k_sr1(p) = k_sr1 + (p - p0) AA, k_sr2: BB, k_st1: CC, k_st2: DD
</pre>
<p>The fields are expanded in circumferential harmonics n = 0..N (parameter <code>harmonics</code>); each harmonic block M q.. + (G + C) q. + K q = Q is integrated exactly per internal step (<code>internal_step</code>) in the fixed (Eulerian) frame, where a road load fixed in space is time-invariant (docs/MODEL.md section 6). The road contact is a tread layer of stiffness k<sub>t</sub> and damping c<sub>t</sub> per unit length with regularised Coulomb friction, evaluated at <code>contact_points</code> stations.</p>
<h2>Coupling conventions</h2>
<ul>
<li>Frame: X forward, Z up, fixed-frame angle &phi; counter-clockwise from +X; the contact is at &phi; = &minus;&pi;/2.</li>
<li><code>hub_coupling = 0</code> (motion in): inputs <code>hub_x, hub_z, hub_vx, hub_vz, wheel_omega</code>; outputs <code>Fx_hub, Fz_hub, My_hub</code>, the forces the tyre exerts ON the wheel centre in the wheel-centre frame: at static load on a flat road Fz_hub &gt; 0 (the tyre pushes the hub up).</li>
<li><code>hub_coupling = 1</code> (force in): <code>hub_fx, hub_fz, hub_my</code> act on the wheel mass m<sub>w</sub> (Eq. 17e-g); outputs <code>hub_x_out, hub_z_out, hub_vx_out, hub_vz_out</code>.</li>
<li><code>hub_z</code> is measured from the height at which the unloaded tyre just touches the flat road (hub_z &lt; 0 loads the tyre).</li>
<li>Hammer test: input <code>belt_load_radial</code> (N, outward +) at parameter <code>belt_load_angle</code>; sensors <code>sensor[i].belt_ur</code> (m) and <code>sensor[i].belt_ar</code> (m/s&sup2;) at <code>sensor_angle[i]</code>.</li>
<li>Motion in: over a communication step the hub moves on from <code>hub_z</code> with <code>hub_vz</code> (first-order hold; with fmi2SetRealInputDerivatives: with der(hub_z), and hub_vz ramps with der(hub_vz)); <code>hub_x</code> moves with der(hub_x) when given, else with <code>hub_vx</code>. <code>Fx_hub, Fz_hub, My_hub</code> are the means over the step (impulse / step size): the power the master puts into the tyre is then the one the tyre receives, and the coupling is stable at the communication steps vehicle masters use. The other inputs are held over the step at the mean of their first-order ramps. Each communication step is sub-stepped with min(remaining, internal_step) and lands exactly on t + h.</li>
<li>No output depends directly on an input (ModelStructure dependencies are empty): the outputs belong to the state the last step reached and change only with the next step; the directional derivatives are 0 accordingly. The step's sensitivity to the inputs is available through fmi2GetFMUstate / fmi2DoStep / fmi2SetFMUstate.</li>
<li>A step that runs away (a non-finite state, or a hub force above K<sub>d</sub>&middot;R, the force of displacing the hub by a whole belt radius against the tyre's direct hub stiffness) returns fmi2Error with a log line naming the step and the bound; the FMU keeps the state of the step's start (continue with fmi2SetFMUstate or fmi2Reset).</li>
</ul>
<h2>Validity limits</h2>
<ul>
<li>Planar (in-plane) dynamics only: no lateral, camber or out-of-plane modes; linear ring kinematics (small displacements relative to R).</li>
<li>Harmonic truncation: content above roughly the N-th ring mode is not represented; with the default N the model is meant for 0&ndash;300 Hz.</li>
<li>Parameters GL073A are identified from modal tests at standstill (Tables 1&ndash;3); EA, E<sub>s</sub>A<sub>s</sub>, m<sub>w</sub>, I<sub>w</sub> are not in the paper (erratum E19). The sign of the pressure law (Table 3) is uncertain (erratum E20).</li>
<li>Rolling: rotation enters through &Omega; = rolling speed / R (gyroscopic and centrifugal terms); no thermal or wear effects.</li>
</ul>
<h2>Resources</h2>
"#);
    h.push_str(&format!("<p><code>resources/{DEFAULT_TIRE_FILE}</code>: tire parameters (TOML, override with <code>tire_file</code>); <code>resources/{DEFAULT_ROAD_FILE}</code>: road profile <code>distance_m,height_m</code> (override with <code>road_profile_file</code>, empty = flat).</p>\n"));
    h.push_str("<h2>Variables</h2>\n<table><tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>\n");
    for v in variables() {
        let start = match v.start {
            Start::None => String::new(),
            Start::Real(x) => format!("{x}"),
            Start::Integer(k) => k.to_string(),
            Start::Boolean(b) => b.to_string(),
            Start::String(s) => format!("\"{s}\""),
        };
        let ty = match v.ty {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        };
        let cau = match v.causality {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        };
        let var = match v.variability {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        };
        h.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{ty}</td><td>{cau}</td><td>{var}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(&v.name),
            v.vr,
            esc(v.unit),
            esc(&start),
            esc(&v.description)
        ));
    }
    h.push_str("</table>\n</body></html>\n");
    h
}
