//! Value access: fmi2Get*/fmi2Set* through the variable table, and fmi2SetRealInputDerivatives.

use super::{CallResult, FmiState, Instance, Slot, err, table};
use crate::setup::{apply_config, config_real, input, input_mut};
use crate::variables::{
    Binding, Causality, ConfigField, InputField, OutputField, SensorField, Start, Var, VarType,
    Variability,
};
use ringtire::params::TireParams;
use ringtire_sim::SlaveOutputs;

/// A hub output (always current after a step); every other output binding needs the complete
/// outputs. Non-output bindings count as hub (they need nothing from the engine's outputs).
fn is_hub_output(b: Binding) -> bool {
    match b {
        Binding::Output(f) => !matches!(
            f,
            OutputField::ContactLength
                | OutputField::ContactCenter
                | OutputField::TotalEnergy
                | OutputField::EffectiveRollingRadius
                | OutputField::LongitudinalSlip
                | OutputField::ContactPointX
                | OutputField::ContactPointZ
        ),
        Binding::Sensor(..) => false,
        _ => true,
    }
}

#[inline]
fn output_value(o: &SlaveOutputs, b: Binding) -> f64 {
    match b {
        Binding::Output(f) => match f {
            OutputField::FxHub => o.fx_hub_n,
            OutputField::FzHub => o.fz_hub_n,
            OutputField::MyHub => o.my_hub_nm,
            OutputField::HubX => o.hub_x_m,
            OutputField::HubZ => o.hub_z_m,
            OutputField::HubVx => o.hub_vx_mps,
            OutputField::HubVz => o.hub_vz_mps,
            OutputField::ContactLength => o.contact_length_m,
            OutputField::ContactCenter => o.contact_center_m,
            OutputField::Deflection => o.deflection_m,
            OutputField::TotalEnergy => o.total_energy_j,
            OutputField::EffectiveRollingRadius => o.effective_rolling_radius_m,
            OutputField::LongitudinalSlip => o.longitudinal_slip,
            OutputField::ContactPointX => o.contact_point_x_m,
            OutputField::ContactPointZ => o.contact_point_z_m,
        },
        Binding::Sensor(i, f) => {
            let s = &o.sensors[i];
            match f {
                SensorField::BeltUr => s.belt_ur_m,
                SensorField::BeltUt => s.belt_ut_m,
                SensorField::BeltVr => s.belt_vr_mps,
                SensorField::BeltAr => s.belt_ar_mps2,
                SensorField::SideUr => s.side_ur_m,
                SensorField::SideUt => s.side_ut_m,
            }
        }
        _ => f64::NAN,
    }
}

impl Instance {
    pub(super) fn lookup(&self, ty: VarType, vr: u32) -> CallResult<&'static Var> {
        table()
            .lookup(ty, vr)
            .ok_or_else(|| err(format!("unknown {ty:?} value reference {vr}")))
    }

    // ---- get ----

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        let tab = table();
        // Only in Initialization Mode can outputs be read before the engine exists.
        let needs_engine = self.data.state == FmiState::InitializationMode
            && vrs.iter().any(|&vr| {
                matches!(
                    tab.slot(VarType::Real, vr).map(|v| v.causality),
                    Some(Causality::Output)
                )
            });
        if needs_engine {
            self.ensure_engine()?;
        }
        if !self.data.out_complete
            && vrs.iter().any(|&vr| {
                tab.slot(VarType::Real, vr)
                    .is_some_and(|v| !is_hub_output(v.binding))
            })
            && let Some(e) = self.data.engine.as_mut()
        {
            self.data.out = *e.outputs();
            self.data.out_complete = true;
        }
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            let Some(s) = tab.slot(VarType::Real, *vr) else {
                return Err(err(format!("unknown Real value reference {vr}")));
            };
            *o = match s.binding {
                Binding::Input(f) => input(&self.data.inputs, f),
                Binding::Output(_) | Binding::Sensor(..) => output_value(&self.data.out, s.binding),
                Binding::SensorAngle(i) => self.data.setup.sensor_angles_rad[i],
                Binding::Config(f) => config_real(&self.data.setup, f),
                Binding::TireParam(sym) => self
                    .data
                    .setup
                    .params
                    .get_symbol(sym)
                    .map_err(|m| err(format!("{sym}: {m}")))?,
            };
        }
        Ok(())
    }

    pub fn get_integer(&self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            let v = self.lookup(VarType::Integer, *vr)?;
            let s = &self.data.setup;
            *o = match v.binding {
                Binding::Config(ConfigField::Harmonics) => s.harmonics,
                Binding::Config(ConfigField::HubCoupling) => s.hub_coupling,
                Binding::Config(ConfigField::ContactPoints) => s.contact_points,
                _ => return Err(err(format!("{} is not readable as Integer", v.name))),
            };
        }
        Ok(())
    }

    pub fn get_boolean(&self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            let v = self.lookup(VarType::Boolean, *vr)?;
            let s = &self.data.setup;
            *o = match v.binding {
                Binding::Config(ConfigField::ContactEnabled) => s.contact_enabled,
                Binding::Config(ConfigField::DampingEnabled) => s.damping_enabled,
                _ => return Err(err(format!("{} is not readable as Boolean", v.name))),
            };
        }
        Ok(())
    }

    /// String values, as owned strings (the C layer keeps them alive until the next call).
    pub fn get_string(&self, vrs: &[u32], out: &mut Vec<String>) -> CallResult {
        out.clear();
        for vr in vrs {
            let v = self.lookup(VarType::String, *vr)?;
            out.push(match v.binding {
                Binding::Config(ConfigField::TireFile) => self.data.tire_file.clone(),
                Binding::Config(ConfigField::RoadProfileFile) => {
                    self.data.road_profile_file.clone()
                }
                _ => return Err(err(format!("{} is not readable as String", v.name))),
            });
        }
        Ok(())
    }

    // ---- set ----

    /// Can `v` be set in the current state? (FMI 2.0.4 §4.2.4 and the variability rules.)
    fn check_settable(&self, v: &Var) -> CallResult {
        let st = self.data.state;
        match v.causality {
            Causality::Input => Ok(()),
            Causality::Parameter => match (v.variability, st) {
                (_, FmiState::Instantiated | FmiState::InitializationMode) => Ok(()),
                (Variability::Tunable, FmiState::StepComplete) => Ok(()),
                _ => Err(err(format!(
                    "{} is a fixed parameter and cannot be set in state {st:?}",
                    v.name
                ))),
            },
            _ => Err(err(format!(
                "{} has causality {:?} and cannot be set",
                v.name, v.causality
            ))),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> CallResult {
        let tab = table();
        for (vr, &x) in vrs.iter().zip(vals.iter()) {
            // Hot path: a finite input needs no further checks (inputs are settable in every
            // state that allows fmi2SetReal).
            if let Some(Slot {
                binding: Binding::Input(f),
                causality: Causality::Input,
                ..
            }) = tab.slot(VarType::Real, *vr)
                && x.is_finite()
            {
                *input_mut(&mut self.data.inputs, f) = x;
                *input_mut(&mut self.data.input_der, f) = 0.0;
                continue;
            }
            let v = self.lookup(VarType::Real, *vr)?;
            self.check_settable(v)?;
            if !x.is_finite() {
                return Err(err(format!(
                    "{} (vr {vr}): value {x} is not finite",
                    v.name
                )));
            }
            match v.binding {
                Binding::Input(f) => {
                    if f == InputField::InflationPressure && x < 0.0 {
                        return Err(err(format!("inflation_pressure {x} Pa must be >= 0")));
                    }
                    // Once stepping, the parameters are final: check against their range now
                    // (before, the parameters may still change: fmi2ExitInitializationMode checks).
                    if f == InputField::InflationPressure
                        && self.data.state == FmiState::StepComplete
                    {
                        self.data
                            .setup
                            .params
                            .check_pressure(x)
                            .map_err(|m| err(format!("inflation_pressure: {m}")))?;
                    }
                    *input_mut(&mut self.data.inputs, f) = x;
                    *input_mut(&mut self.data.input_der, f) = 0.0;
                }
                Binding::SensorAngle(i) => {
                    self.data.setup.sensor_angles_rad[i] = x;
                    self.data.dirty = true;
                }
                Binding::Config(f) => {
                    let ok = match f {
                        ConfigField::InternalStep => x > 0.0 && x <= 1.0,
                        ConfigField::BeltLoadAngle => true,
                        _ => x >= 0.0,
                    };
                    if !ok {
                        return Err(err(format!(
                            "{}: value {x} {} out of range",
                            v.name, v.unit
                        )));
                    }
                    let _ = apply_config(&mut self.data.setup, f, &Start::Real(x));
                    self.data.dirty = true;
                }
                Binding::TireParam(sym) => {
                    // Writing the current value is a no-op: a master that writes back every
                    // start value must not switch on extensions or change the damping model.
                    if self
                        .data
                        .setup
                        .params
                        .get_symbol(sym)
                        .is_ok_and(|c| c.to_bits() == x.to_bits())
                    {
                        continue;
                    }
                    self.data
                        .setup
                        .params
                        .set_symbol(sym, x)
                        .map_err(|m| err(format!("{}: {m}", v.name)))?;
                    self.data.overrides.retain(|(s, _)| *s != sym);
                    self.data.overrides.push((sym, x));
                    self.data.dirty = true;
                }
                Binding::Output(_) | Binding::Sensor(..) => unreachable_setter(v)?,
            }
        }
        Ok(())
    }

    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> CallResult {
        for (vr, &x) in vrs.iter().zip(vals.iter()) {
            let v = self.lookup(VarType::Integer, *vr)?;
            self.check_settable(v)?;
            if let Some((lo, hi)) = v.int_range
                && (x < lo || x > hi)
            {
                return Err(err(format!(
                    "{} (vr {vr}): value {x} outside [{lo}, {hi}]",
                    v.name
                )));
            }
            if let Binding::Config(f) = v.binding {
                apply_config(&mut self.data.setup, f, &Start::Integer(x))
                    .map_err(|m| err(format!("{}: {m}", v.name)))?;
                self.data.dirty = true;
            }
        }
        Ok(())
    }

    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[bool]) -> CallResult {
        for (vr, &x) in vrs.iter().zip(vals.iter()) {
            let v = self.lookup(VarType::Boolean, *vr)?;
            self.check_settable(v)?;
            if let Binding::Config(f) = v.binding {
                apply_config(&mut self.data.setup, f, &Start::Boolean(x))
                    .map_err(|m| err(format!("{}: {m}", v.name)))?;
                self.data.dirty = true;
            }
        }
        Ok(())
    }

    pub fn set_string(&mut self, vrs: &[u32], vals: &[&str]) -> CallResult {
        for (vr, &x) in vrs.iter().zip(vals.iter()) {
            let v = self.lookup(VarType::String, *vr)?;
            self.check_settable(v)?;
            match v.binding {
                Binding::Config(ConfigField::TireFile) => {
                    let path = self.resolve(x, "tire_file")?;
                    let mut p = TireParams::from_toml_file(&path)
                        .map_err(|m| err(format!("tire_file \"{}\": {m}", path.display())))?;
                    for (sym, val) in &self.data.overrides {
                        p.set_symbol(sym, *val)
                            .map_err(|m| err(format!("{sym} (set earlier): {m}")))?;
                    }
                    self.data.setup.params = p;
                    self.data.tire_file = x.to_string();
                }
                Binding::Config(ConfigField::RoadProfileFile) => {
                    if !x.is_empty() {
                        let path = self.resolve(x, "road_profile_file")?;
                        if !path.is_file() {
                            return Err(err(format!(
                                "road_profile_file \"{}\" does not exist",
                                path.display()
                            )));
                        }
                    }
                    self.data.road_profile_file = x.to_string();
                }
                _ => return Err(err(format!("{} is not a String parameter", v.name))),
            }
            self.data.dirty = true;
        }
        Ok(())
    }

    /// fmi2SetRealInputDerivatives: order 1 only, kept until fmi2SetReal of that input; the
    /// next steps use them as first-order holds (see `step_engine`).
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        vals: &[f64],
    ) -> CallResult {
        for ((vr, &ord), &x) in vrs.iter().zip(orders.iter()).zip(vals.iter()) {
            let v = self.lookup(VarType::Real, *vr)?;
            if v.causality != Causality::Input {
                return Err(err(format!("{} is not an input", v.name)));
            }
            if ord != 1 {
                return Err(err(format!(
                    "{}: derivative order {ord} not supported (only 1)",
                    v.name
                )));
            }
            if !x.is_finite() {
                return Err(err(format!("{}: derivative {x} is not finite", v.name)));
            }
            if let Binding::Input(f) = v.binding {
                *input_mut(&mut self.data.input_der, f) = x;
            }
        }
        Ok(())
    }
}

fn unreachable_setter(v: &Var) -> CallResult {
    Err(err(format!("{} cannot be set", v.name)))
}
