//! Variable table → `modelDescription.xml`, and FMPy-style validation of the table.
//!
//! Standard library only (included by `build.rs`). Validation collects every problem instead of
//! stopping at the first, like `fmpy.validation.validate_model_description`; the rules cite the
//! FMI 2.0.4 specification section they enforce.

use super::variables::{Causality, Initial, Start, UNITS, Var, VarType, Variability};
use std::collections::{BTreeSet, HashSet};
use std::fmt::Write as _;

/// modelIdentifier and model name.
pub const MODEL_IDENTIFIER: &str = "RingTire";
/// Default experiment (s).
pub const DEFAULT_START: f64 = 0.0;
pub const DEFAULT_STOP: f64 = 1.0;
pub const DEFAULT_STEP: f64 = 1.0e-3;
/// Log categories (FMI 2.0 §2.2.4 recommended names).
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logStatusWarning", "warnings"),
    ("logStatusDiscard", "discarded steps"),
    ("logStatusError", "errors (always on)"),
    ("logAll", "all messages, including debug information"),
];

fn causality_str(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

fn variability_str(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn initial_str(i: Initial) -> Option<&'static str> {
    match i {
        Initial::None => None,
        Initial::Exact => Some("exact"),
        Initial::Approx => Some("approx"),
        Initial::Calculated => Some("calculated"),
    }
}

/// XML attribute escaping.
pub fn xml_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            _ => o.push(c),
        }
    }
    o
}

/// Shortest round-trip text of an f64 (Rust's `{:?}` is exact and round-trips).
pub fn real_str(x: f64) -> String {
    let s = format!("{x:?}");
    s.replace("e", "E")
}

/// Legal (causality, variability, initial) combinations, FMI 2.0.4 §2.2.7 tables on
/// causality/variability and on `initial`. Returns the allowed initial values, or None if the
/// causality/variability pair itself is illegal.
pub fn allowed_initial(c: Causality, v: Variability) -> Option<&'static [Initial]> {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    match (c, v) {
        (C::Parameter, V::Fixed | V::Tunable) => Some(&[I::Exact]),
        (C::CalculatedParameter, V::Fixed | V::Tunable) => Some(&[I::Approx, I::Calculated]),
        (C::Input, V::Discrete | V::Continuous) => Some(&[I::None]),
        (C::Output, V::Constant) => Some(&[I::Exact]),
        (C::Output, V::Discrete | V::Continuous) => Some(&[I::Calculated, I::Exact, I::Approx]),
        (C::Local, V::Constant) => Some(&[I::Exact]),
        (C::Local, V::Fixed | V::Tunable) => Some(&[I::Calculated, I::Approx]),
        (C::Local, V::Discrete | V::Continuous) => Some(&[I::Calculated, I::Exact, I::Approx]),
        _ => None,
    }
}

/// Outputs and initial unknowns with their 1-based dependency indices (ModelStructure, §2.2.8).
pub struct Structure {
    pub outputs: Vec<(usize, Vec<usize>)>,
    pub initial_unknowns: Vec<(usize, Vec<usize>)>,
}

/// Dependencies. No output depends directly on an input: the outputs at a communication point
/// belong to the state the last step reached (the hub forces are that step's means), and
/// fmi2SetReal of an input changes them only through the next step (`dependencies=""`; the
/// directional derivatives are 0 accordingly). Initial unknowns depend on the inputs and on every
/// parameter with initial="exact" (they set the initial equilibrium).
pub fn structure(vars: &[Var]) -> Structure {
    let mut knowns_init: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            v.causality == Causality::Input
                || (v.causality == Causality::Parameter
                    && v.initial == Initial::Exact
                    && v.ty != VarType::String)
        })
        .map(|(i, _)| i + 1)
        .collect();
    knowns_init.sort_unstable();
    let outputs = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| (i + 1, Vec::new()))
        .collect();
    let initial_unknowns = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output
                && matches!(v.initial, Initial::Approx | Initial::Calculated))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(i, _)| (i + 1, knowns_init.clone()))
        .collect();
    Structure {
        outputs,
        initial_unknowns,
    }
}

/// Every problem with the table, empty when it is valid.
pub fn validate(vars: &[Var]) -> Vec<String> {
    let mut p = Vec::new();
    let mut names = HashSet::new();
    let mut vrs = HashSet::new();
    let units: HashSet<&str> = UNITS.iter().map(|u| u.0).collect();
    for (idx, v) in vars.iter().enumerate() {
        let at = format!("variable {} \"{}\" (vr {})", idx + 1, v.name, v.vr);
        check_identity(v, &at, &mut names, &mut vrs, &mut p);
        check_kind(v, &at, &mut p);
        check_start(v, &at, &mut p);
        check_unit_and_description(v, &at, &units, &mut p);
    }
    check_unit_definitions(&mut p);
    check_structure(vars, &mut p);
    p
}

/// Name and value reference: unique, and the name a legal structured name.
fn check_identity<'a>(
    v: &'a Var,
    at: &str,
    names: &mut HashSet<&'a str>,
    vrs: &mut HashSet<u32>,
    p: &mut Vec<String>,
) {
    // §2.2.7: names unique.
    if !names.insert(v.name.as_str()) {
        p.push(format!("{at}: duplicate name"));
    }
    // §2.2.7: value references unique per base type; we require them unique overall.
    if !vrs.insert(v.vr) {
        p.push(format!("{at}: duplicate value reference"));
    }
    if !structured_name_ok(&v.name) {
        p.push(format!(
            "{at}: name is not a legal structured name (§2.2.9)"
        ));
    }
}

/// Causality, variability and initial: a legal combination (FMI 2.0 §2.2.7).
fn check_kind(v: &Var, at: &str, p: &mut Vec<String>) {
    match allowed_initial(v.causality, v.variability) {
        None => p.push(format!(
            "{at}: illegal combination causality={} variability={}",
            causality_str(v.causality),
            variability_str(v.variability)
        )),
        Some(allowed) if !allowed.contains(&v.initial) => p.push(format!(
            "{at}: initial={:?} not allowed for causality={} variability={}",
            v.initial,
            causality_str(v.causality),
            variability_str(v.variability)
        )),
        _ => {}
    }
    // §2.2.7: Real variables must not be 'continuous' unless Real.
    if v.ty != VarType::Real && v.variability == Variability::Continuous {
        p.push(format!("{at}: only Real variables may be continuous"));
    }
}

/// The start value: present when required, of the variable's type, finite, inside its range.
fn check_start(v: &Var, at: &str, p: &mut Vec<String>) {
    // Start value rules: required for exact/approx and inputs, forbidden for calculated.
    let needs_start =
        matches!(v.initial, Initial::Exact | Initial::Approx) || v.causality == Causality::Input;
    let has_start = v.start != Start::None;
    if needs_start && !has_start {
        p.push(format!("{at}: start value required"));
    }
    if v.initial == Initial::Calculated && has_start {
        p.push(format!(
            "{at}: no start value allowed with initial=calculated"
        ));
    }
    let type_ok = matches!(
        (&v.start, v.ty),
        (Start::None, _)
            | (Start::Real(_), VarType::Real)
            | (Start::Integer(_), VarType::Integer)
            | (Start::Boolean(_), VarType::Boolean)
            | (Start::String(_), VarType::String)
    );
    if !type_ok {
        p.push(format!("{at}: start value type does not match {:?}", v.ty));
    }
    if let Start::Real(x) = v.start
        && !x.is_finite()
    {
        p.push(format!("{at}: start value {x} is not finite"));
    }
    if let Some((lo, hi)) = v.real_range {
        let (lo, hi) = (lo.unwrap_or(f64::NEG_INFINITY), hi.unwrap_or(f64::INFINITY));
        if v.ty != VarType::Real || lo.is_nan() || hi.is_nan() || lo > hi {
            p.push(format!("{at}: bad real range [{lo}, {hi}]"));
        } else if let Start::Real(x) = v.start
            && (x < lo || x > hi)
        {
            p.push(format!("{at}: start {x} outside [{lo}, {hi}]"));
        }
    }
    if let (Start::Integer(x), Some((lo, hi))) = (&v.start, v.int_range)
        && (*x < lo || *x > hi)
    {
        p.push(format!("{at}: start {x} outside [{lo}, {hi}]"));
    }
}

/// A declared unit on every Real (and only there), and a description.
fn check_unit_and_description(v: &Var, at: &str, units: &HashSet<&str>, p: &mut Vec<String>) {
    // Units: every Real has one and it is declared.
    if v.ty == VarType::Real {
        if v.unit.is_empty() {
            p.push(format!("{at}: Real variable without unit"));
        } else if !units.contains(v.unit) {
            p.push(format!(
                "{at}: unit \"{}\" not declared in UnitDefinitions",
                v.unit
            ));
        }
    } else if !v.unit.is_empty() {
        p.push(format!("{at}: unit on a non-Real variable"));
    }
    if v.description.is_empty() {
        p.push(format!("{at}: missing description"));
    }
}

/// Every unit declared once.
fn check_unit_definitions(p: &mut Vec<String>) {
    let mut unit_names = HashSet::new();
    for (u, _) in UNITS {
        if !unit_names.insert(*u) {
            p.push(format!("unit \"{u}\" declared twice"));
        }
    }
}

/// §2.2.8 ModelStructure: Outputs = exactly the outputs, ascending; InitialUnknowns = outputs
/// with initial approx/calculated (+ calculated parameters), ascending; dependencies only on
/// knowns.
fn check_structure(vars: &[Var], p: &mut Vec<String>) {
    let s = structure(vars);
    let expect_out: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    let got_out: Vec<usize> = s.outputs.iter().map(|o| o.0).collect();
    if got_out != expect_out {
        p.push("ModelStructure/Outputs does not list every output exactly once in order".into());
    }
    if expect_out.is_empty() {
        p.push("the model has no outputs".into());
    }
    check_sorted_unique(&got_out, "ModelStructure/Outputs", p);
    let got_iu: Vec<usize> = s.initial_unknowns.iter().map(|o| o.0).collect();
    check_sorted_unique(&got_iu, "ModelStructure/InitialUnknowns", p);
    for (i, deps) in &s.outputs {
        check_sorted_unique(deps, &format!("dependencies of output {i}"), p);
        for d in deps {
            match vars.get(d - 1) {
                Some(k) if k.causality == Causality::Input => {}
                _ => p.push(format!("output {i}: dependency {d} is not an input")),
            }
        }
    }
    for (i, deps) in &s.initial_unknowns {
        check_sorted_unique(deps, &format!("dependencies of initial unknown {i}"), p);
        for d in deps {
            match vars.get(d - 1) {
                Some(k)
                    if k.causality == Causality::Input
                        || (k.causality == Causality::Parameter && k.initial == Initial::Exact) => {
                }
                _ => p.push(format!(
                    "initial unknown {i}: dependency {d} is not a known"
                )),
            }
        }
    }
}

fn check_sorted_unique(v: &[usize], what: &str, p: &mut Vec<String>) {
    let set: BTreeSet<usize> = v.iter().copied().collect();
    if set.len() != v.len() || !v.windows(2).all(|w| w[0] < w[1]) {
        p.push(format!("{what}: indices must be unique and ascending"));
    }
}

/// Structured-name grammar of FMI 2.0 §2.2.9, restricted to what this table uses:
/// `ident ( '[' digits ']' )? ( '.' ident ( '[' digits ']' )? )*`.
pub fn structured_name_ok(name: &str) -> bool {
    name.split('.').all(|part| {
        let (id, idx) = match part.find('[') {
            Some(k) => (&part[..k], Some(&part[k..])),
            None => (part, None),
        };
        let id_ok = id
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        let idx_ok = idx.is_none_or(|s| {
            s.len() > 2
                && s.starts_with('[')
                && s.ends_with(']')
                && s[1..s.len() - 1].chars().all(|c| c.is_ascii_digit())
        });
        id_ok && idx_ok
    })
}

/// Render `modelDescription.xml` with the given GUID.
pub fn render(vars: &[Var], guid: &str, version: &str) -> String {
    let mut x = String::new();
    render_header(&mut x, guid, version);
    render_unit_definitions(&mut x);
    render_type_definitions(&mut x);
    render_log_categories_and_experiment(&mut x);
    let _ = writeln!(x, "  <ModelVariables>");
    for (i, v) in vars.iter().enumerate() {
        render_variable(&mut x, i, v);
    }
    let _ = writeln!(x, "  </ModelVariables>");
    render_model_structure(&mut x, vars);
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// The XML declaration, the root element's opening tag and the CoSimulation capabilities.
fn render_header(x: &mut String, guid: &str, version: &str) {
    let _ = writeln!(x, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        x,
        "<!-- GENERATED by crates/ringtire-fmi/build.rs from src/variables.rs. Do not edit. -->"
    );
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{MODEL_IDENTIFIER}\" guid=\"{guid}\"\n  \
         description=\"Flexible belt ring on an elastic continuous sidewall ring on a wheel (Appl. Sci. 2018, 8, 2064), planar, modal expansion, rolling contact\"\n  \
         author=\"ringtire project\" version=\"{version}\" generationTool=\"ringtire-fmi build.rs\"\n  \
         variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">"
    );
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" needsExecutionTool=\"false\" \
         canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"true\" \
         maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
         providesDirectionalDerivative=\"true\"/>"
    );
}

/// UnitDefinitions: every unit of [`UNITS`] with its SI exponents.
fn render_unit_definitions(x: &mut String) {
    let _ = writeln!(x, "  <UnitDefinitions>");
    const BASE: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];
    for (name, exps) in UNITS {
        let mut attrs = String::new();
        for (b, e) in BASE.iter().zip(exps.iter()) {
            if *e != 0 {
                let _ = write!(attrs, " {b}=\"{e}\"");
            }
        }
        let _ = writeln!(
            x,
            "    <Unit name=\"{}\">\n      <BaseUnit{attrs}/>\n    </Unit>",
            xml_escape(name)
        );
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
}

/// TypeDefinitions: the `hub_coupling` enumeration.
fn render_type_definitions(x: &mut String) {
    let _ = writeln!(x, "  <TypeDefinitions>");
    let _ = writeln!(x, "    <SimpleType name=\"HubCoupling\">");
    let _ = writeln!(x, "      <Enumeration>");
    let _ = writeln!(
        x,
        "        <Item name=\"motion_in\" value=\"0\" description=\"hub motion in, hub forces out\"/>"
    );
    let _ = writeln!(
        x,
        "        <Item name=\"force_in\" value=\"1\" description=\"hub forces in, hub motion out\"/>"
    );
    let _ = writeln!(x, "      </Enumeration>");
    let _ = writeln!(x, "    </SimpleType>");
    let _ = writeln!(x, "  </TypeDefinitions>");
}

/// LogCategories and DefaultExperiment.
fn render_log_categories_and_experiment(x: &mut String) {
    let _ = writeln!(x, "  <LogCategories>");
    for (n, d) in LOG_CATEGORIES {
        let _ = writeln!(x, "    <Category name=\"{n}\" description=\"{d}\"/>");
    }
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        real_str(DEFAULT_START),
        real_str(DEFAULT_STOP),
        real_str(DEFAULT_STEP)
    );
}

/// One ScalarVariable (index `i` + 1).
fn render_variable(x: &mut String, i: usize, v: &Var) {
    let _ = writeln!(x, "    <!-- index {} -->", i + 1);
    let mut head = format!(
        "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        xml_escape(&v.name),
        v.vr,
        xml_escape(&v.description),
        causality_str(v.causality),
        variability_str(v.variability)
    );
    if let Some(init) = initial_str(v.initial) {
        let _ = write!(head, " initial=\"{init}\"");
    }
    let _ = writeln!(x, "{head}>");
    let start = match &v.start {
        Start::None => String::new(),
        Start::Real(r) => format!(" start=\"{}\"", real_str(*r)),
        Start::Integer(k) => format!(" start=\"{k}\""),
        Start::Boolean(b) => format!(" start=\"{b}\""),
        Start::String(s) => format!(" start=\"{}\"", xml_escape(s)),
    };
    let elem = match v.ty {
        VarType::Real => {
            let mut range = String::new();
            if let Some((lo, hi)) = v.real_range {
                if let Some(lo) = lo {
                    range.push_str(&format!(" min=\"{}\"", real_str(lo)));
                }
                if let Some(hi) = hi {
                    range.push_str(&format!(" max=\"{}\"", real_str(hi)));
                }
            }
            format!("<Real unit=\"{}\"{range}{start}/>", xml_escape(v.unit))
        }
        VarType::Integer if v.name == "hub_coupling" => {
            format!("<Enumeration declaredType=\"HubCoupling\"{start}/>")
        }
        VarType::Integer => match v.int_range {
            Some((lo, hi)) => format!("<Integer min=\"{lo}\" max=\"{hi}\"{start}/>"),
            None => format!("<Integer{start}/>"),
        },
        VarType::Boolean => format!("<Boolean{start}/>"),
        VarType::String => format!("<String{start}/>"),
    };
    let _ = writeln!(x, "      {elem}");
    let _ = writeln!(x, "    </ScalarVariable>");
}

/// ModelStructure: Outputs and InitialUnknowns with their dependencies.
fn render_model_structure(x: &mut String, vars: &[Var]) {
    let s = structure(vars);
    let deps = |d: &[usize]| {
        d.iter()
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let _ = writeln!(x, "  <ModelStructure>");
    let _ = writeln!(x, "    <Outputs>");
    for (i, d) in &s.outputs {
        let _ = writeln!(
            x,
            "      <Unknown index=\"{i}\" dependencies=\"{}\"/>",
            deps(d)
        );
    }
    let _ = writeln!(x, "    </Outputs>");
    let _ = writeln!(x, "    <InitialUnknowns>");
    for (i, d) in &s.initial_unknowns {
        let _ = writeln!(
            x,
            "      <Unknown index=\"{i}\" dependencies=\"{}\"/>",
            deps(d)
        );
    }
    let _ = writeln!(x, "    </InitialUnknowns>");
    let _ = writeln!(x, "  </ModelStructure>");
}
