//! The controller FMU: a dual-arm controller of the registry
//! ([`dualarm_sim::controllers::REGISTRY`]) with the scenario's path inside, as a machine would
//! run it: the sensor readings in (under the plant FMU's output names), the valve commands out
//! (under its input names), with its estimates and the desired pose.
//!
//! A step from t computes the commands for [t, t + dt] from the inputs at t (the controller's
//! tick, then the path at t as the closed loop reads it: [`dualarm_sim::dual_arm_run`]); a master
//! that sets the plant's valves from these outputs and then steps the plant from t runs the
//! closed loop of `Simulator.run`. The controller is built from the readings of its first step
//! (as a run builds it from the plant's first measurements).
//!
//! The scenario's sensor monitor ([`dualarm_sim::sensor_monitor`], `[monitor]`) checks the
//! readings of every step before the controller sees them, as in the closed loop: a frozen or
//! departed reading is replaced by its partner's and its arm's adaptation held, and the flags
//! are outputs (`arm1.J2.sensor_flag`, a dead wrist's `arm1.wrist.sensor_flag`).

use crate::Slave;
use crate::variables::{self, BitsPorts, Causality, GroupVisitor, Port, visit_axes, visit_valves};
use dualarm_model::bits::{BitsVisitor, visit_f64s, visit_flag};
use dualarm_model::spatial::quaternion_wxyz;
use dualarm_model::{DOF, Measurements, ValveCommands, Wrench};
use dualarm_sim::Scenario;
use dualarm_sim::controllers::{self, ControlledMachine, Controller, ControllerEntry, Runs};
use dualarm_sim::log::{Channel, Log, LogLayout};
use dualarm_sim::sensor_monitor::{self, RunMonitor};
use dualarm_sim::setup::Setup;
use dualarm_sim::trajectory::Path;

/// The estimates a controller FMU outputs: (controller, log channel, entry, name).
const ESTIMATES: &[(&str, &str, usize, &str)] = &[
    ("cmc", "mass_estimate", 0, "object.mass_estimate"),
    (
        "pc-adaptive",
        "payload_mass_estimates",
        0,
        "arm1.payload_mass_estimate",
    ),
    (
        "pc-adaptive",
        "payload_mass_estimates",
        1,
        "arm2.payload_mass_estimate",
    ),
];

/// One output estimate: where in the controller's log row it is, and what it is.
#[derive(Clone, Copy, Debug)]
struct Estimate {
    channel: Channel,
    entry: usize,
    name: &'static str,
    unit: &'static str,
    description: &'static str,
}

/// The controller FMU's model.
pub struct ControllerFmu {
    setup: Setup,
    entry: &'static ControllerEntry,
    machine: ControlledMachine,
    path: Path,
    dt: f64,
    /// Built at the first step, from its readings (`first`).
    control: Option<Box<dyn Controller>>,
    first: Measurements,
    readings: Measurements,
    commands: ValveCommands,
    /// The desired position and quaternion (w, x, y, z) of the last step.
    desired: [f64; 7],
    ticks: u64,
    /// A one-row log of the controller's own channels, for its estimates.
    log: Log,
    channels: Vec<Channel>,
    estimates: Vec<Estimate>,
    estimate_values: Vec<f64>,
    stroke_units: [[&'static str; DOF]; 2],
    /// The sensor monitor, when the scenario's `monitor.enabled`, and its flags of the last step
    /// (zeros without it).
    monitor: Option<RunMonitor>,
    flags: [[f64; DOF]; 2],
    wrist_flags: [f64; 2],
    /// The monitor's warnings as last reported, and those raised since, for the logger. Not
    /// in the FMU state's bits: after a state is set, a flag raised again may be reported again.
    reported: Vec<String>,
    pending: Vec<String>,
}

impl Clone for ControllerFmu {
    fn clone(&self) -> Self {
        Self {
            setup: self.setup.clone(),
            entry: self.entry,
            machine: self.machine.clone(),
            path: self.path.clone(),
            dt: self.dt,
            control: self.control.as_ref().map(|c| c.boxed_clone()),
            first: self.first,
            readings: self.readings,
            commands: self.commands,
            desired: self.desired,
            ticks: self.ticks,
            log: self.log.clone(),
            channels: self.channels.clone(),
            estimates: self.estimates.clone(),
            estimate_values: self.estimate_values.clone(),
            stroke_units: self.stroke_units,
            monitor: self.monitor.clone(),
            flags: self.flags,
            wrist_flags: self.wrist_flags,
            reported: self.reported.clone(),
            pending: self.pending.clone(),
        }
    }
}

fn zero_readings(supply: f64) -> Measurements {
    Measurements {
        q: [Default::default(); 2],
        strokes: [[0.0; DOF]; 2],
        pressures: [[[0.0; 2]; DOF]; 2],
        wrist: [Wrench::zeros(); 2],
        supply,
    }
}

impl ControllerFmu {
    /// The controller `name` of `scenario`; the error names the scenario key or the controller.
    pub fn new(scenario: Scenario, name: &str) -> Result<Self, String> {
        let setup = Setup::build(&scenario).map_err(|e| e.to_string())?;
        let entry = controllers::entry(name).map_err(|e| e.to_string())?;
        if !entry.is_dual_arm() || setup.scenario().spec.single_arm.is_some() {
            return Err(format!(
                "controller.kind: {name:?} is not a dual-arm controller of a dual-arm scenario"
            ));
        }
        let mut layout = LogLayout::new();
        let channels = layout.add_all(entry.channels);
        let log = Log::new(layout, 1).ok_or("the controller's log could not be allocated")?;
        let estimates: Vec<Estimate> = ESTIMATES
            .iter()
            .filter(|e| e.0 == entry.name)
            .filter_map(|&(_, channel, k, name)| {
                let at = entry.channels.iter().position(|c| c.name == channel)?;
                let spec = entry.channels[at];
                Some(Estimate {
                    channel: channels[at],
                    entry: k,
                    name,
                    unit: spec.unit,
                    description: spec.description,
                })
            })
            .collect();
        let machine = ControlledMachine::of(&setup);
        // The supply reading starts at the machine's nominal supply: an importer that leaves it
        // unconnected gets the controller of a constant supply.
        let nominal_supply = setup.plant().arms[0].actuators[0]
            .model
            .supply
            .supply_pressure;
        Ok(Self {
            stroke_units: variables::stroke_units(&setup),
            monitor: RunMonitor::of(&setup),
            flags: [[0.0; DOF]; 2],
            wrist_flags: [0.0; 2],
            reported: Vec::new(),
            pending: Vec::new(),
            dt: machine.dt,
            path: setup.path().clone(),
            machine,
            setup,
            entry,
            control: None,
            first: zero_readings(nominal_supply),
            readings: zero_readings(nominal_supply),
            commands: [[0.0; DOF]; 2],
            desired: [0.0; 7],
            ticks: 0,
            log,
            channels,
            estimate_values: vec![0.0; estimates.len()],
            estimates,
        })
    }

    fn build(&mut self) -> Result<(), String> {
        let Runs::DualArm(build) = self.entry.runs else {
            return Err("controller.kind: not a dual-arm controller".into());
        };
        let scenario = self.setup.scenario();
        let own = scenario.controller_tables.get(self.entry.name);
        let m = self.first;
        let setup = self
            .machine
            .setup(&scenario.spec.controller, own, [m.arm(0), m.arm(1)]);
        self.control = Some(build(&setup).map_err(|e| format!("{}: {}", e.key, e.message))?);
        Ok(())
    }
}

impl Slave for ControllerFmu {
    fn visit(&mut self, v: &mut GroupVisitor<'_>) {
        let units = self.stroke_units;
        let readings = &mut self.readings;
        v(Causality::Input, &mut |p| {
            variables::visit_readings(p, &units, readings)
        });
        let commands = &mut self.commands;
        v(Causality::Output, &mut |p| visit_valves(p, commands));
        let (estimates, values) = (&self.estimates, &mut self.estimate_values);
        v(Causality::Output, &mut |p| {
            for (e, x) in estimates.iter().zip(values.iter_mut()) {
                p.port(
                    &|| Port {
                        name: e.name.into(),
                        unit: match e.unit {
                            "kg" => "kg",
                            _ => "1",
                        },
                        description: e.description.into(),
                    },
                    x,
                );
            }
        });
        let (position, quaternion) = self.desired.split_at_mut(3);
        v(Causality::Output, &mut |p| {
            visit_axes(
                p,
                "object.desired_position",
                &["x", "y", "z"],
                "m",
                "x_d: the path's desired position of {O} at the step's start, world axes",
                position,
            );
            visit_axes(
                p,
                "object.desired_quaternion",
                &["w", "x", "y", "z"],
                "1",
                "The path's desired orientation of {O} at the step's start (w, x, y, z)",
                quaternion,
            );
        });
        let (flags, wrist_flags) = (&mut self.flags, &mut self.wrist_flags);
        v(Causality::Output, &mut |p| {
            variables::visit_sensor_flags(p, flags);
            variables::visit_wrist_flags(p, wrist_flags);
        });
    }

    fn control_period(&self) -> f64 {
        self.dt
    }

    fn initialize(&mut self) -> Result<(), String> {
        Ok(())
    }

    fn tick(&mut self) -> Result<(), String> {
        if self.control.is_none() {
            self.first = self.readings;
            self.build()?;
        }
        let Some(control) = self.control.as_mut() else {
            return Err("the controller was not built".into());
        };
        // Time as the environment counts it: periods from 0.
        let t = self.ticks as f64 * self.dt;
        let desired = self.path.at(t);
        let m = self.readings;
        let raised = self.monitor.as_ref().map(RunMonitor::raised);
        // A DualTick, the monitored tick's.
        let mut out = Default::default();
        sensor_monitor::tick(
            self.monitor.as_mut(),
            t,
            &[m.arm(0), m.arm(1)],
            &desired,
            control.control(),
            &mut out,
        );
        self.commands = out.commands();
        if let Some(monitor) = &self.monitor {
            self.flags = monitor.flags();
            self.wrist_flags = monitor.wrist_flags();
            if Some(monitor.raised()) != raised {
                let now = monitor.warnings();
                let new = now.iter().filter(|w| !self.reported.contains(w));
                // A machine's run has no end yet: what the run's warnings call its end is now.
                self.pending
                    .extend(new.map(|w| w.replace("until the end of the run", "still flagged")));
                self.reported = now;
            }
        }
        self.desired[..3].copy_from_slice(desired.position.as_slice());
        self.desired[3..].copy_from_slice(&quaternion_wxyz(&desired.rotation));
        control.log(&self.channels, &mut self.log);
        for (e, x) in self.estimates.iter().zip(self.estimate_values.iter_mut()) {
            *x = self.log.pending(e.channel)[e.entry];
        }
        self.log.end_row();
        self.log.clear_rows();
        self.ticks += 1;
        Ok(())
    }

    fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.pending)
    }

    fn boxed_clone(&self) -> Box<dyn Slave> {
        Box::new(self.clone())
    }

    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) -> Result<(), String> {
        v.word(&|| "fmu.ticks".into(), &mut self.ticks);
        visit_f64s(
            v,
            &|| "fmu.commands".into(),
            self.commands.as_flattened_mut(),
        );
        visit_f64s(v, &|| "fmu.desired".into(), &mut self.desired);
        visit_f64s(v, &|| "fmu.estimates".into(), &mut self.estimate_values);
        visit_f64s(
            v,
            &|| "fmu.sensor_flags".into(),
            self.flags.as_flattened_mut(),
        );
        visit_f64s(v, &|| "fmu.wrist_flags".into(), &mut self.wrist_flags);
        let mut built = self.control.is_some();
        visit_flag(v, &|| "fmu.built".into(), &mut built);
        if !built {
            self.control = None;
            return Ok(());
        }
        let before = self.first;
        let units = self.stroke_units;
        variables::visit_readings(&mut BitsPorts::new("fmu.first", v), &units, &mut self.first);
        variables::visit_readings(
            &mut BitsPorts::new("fmu.readings", v),
            &units,
            &mut self.readings,
        );
        if self.control.is_none() || before != self.first {
            self.build()?;
        }
        if let Some(control) = self.control.as_mut() {
            control.visit_bits(v);
        }
        if let Some(monitor) = self.monitor.as_mut() {
            monitor.visit_bits(v);
        }
        Ok(())
    }

    fn setup(&self) -> &Setup {
        &self.setup
    }
}
