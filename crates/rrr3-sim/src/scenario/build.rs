//! What a scenario builds: the base pivots, the manipulator, the run settings, the
//! controller, the corridor, and the `Simulation`.

use super::*;

impl Scenario {
    /// The base pivots b1, b2, b3, metres: `manipulator.base_m`, or the equilateral base of
    /// side `manipulator.base_side_m` centred at `manipulator.base_centre_m` (by default the
    /// path's centroid: the mean of 1,000 points equally spaced along the path).
    ///
    /// ```
    /// let sc = rrr3_sim::Scenario::from_toml("[manipulator]\nbase_side_m = 0.54\n")?;
    /// let b = sc.base_pivots()?;
    /// let side = (b[1][0] - b[0][0]).hypot(b[1][1] - b[0][1]);
    /// assert!((side - 0.54).abs() < 1e-12);
    /// // The paper's circle is centred on (0.3, 0.2): so is the base.
    /// let c = [(b[0][0] + b[1][0] + b[2][0]) / 3.0, (b[0][1] + b[1][1] + b[2][1]) / 3.0];
    /// assert!((c[0] - 0.3).abs() < 1e-9 && (c[1] - 0.2).abs() < 1e-9);
    /// # Ok::<(), rrr3_sim::SimError>(())
    /// ```
    ///
    /// # Errors
    /// The range checks of the base ([`SimError::OutOfRange`]), and a bad path when the
    /// centre is the path's centroid.
    pub fn base_pivots(&self) -> Result<[[f64; 2]; 3], SimError> {
        self.validate_base()?;
        let m = &self.manipulator;
        if let Some(base) = m.base_m {
            return Ok(base);
        }
        let b = m.base_side_m.unwrap_or(0.0);
        let c = match m.base_centre_m {
            Some(c) => c,
            None => self.path_centroid()?,
        };
        let (h, d) = (b / 3f64.sqrt(), 0.5 * b / 3f64.sqrt());
        Ok([
            [c[0] - 0.5 * b, c[1] - d],
            [c[0] + 0.5 * b, c[1] - d],
            [c[0], c[1] + h],
        ])
    }

    /// The scenario's mechanism as a (not yet validated) specification; see
    /// [`Scenario::manipulator`] for the validated one.
    ///
    /// # Errors
    /// Those of [`Scenario::base_pivots`].
    pub fn manipulator_spec(&self) -> Result<ManipulatorSpec, SimError> {
        let m = &self.manipulator;
        let body = |mass: f64, inertia: f64| Body {
            mass_kg: mass,
            inertia_kg_m2: inertia,
        };
        Ok(ManipulatorSpec {
            base_m: self.base_pivots()?,
            platform_side_m: m.platform_side_m,
            active_length_m: m.active_length_m,
            passive_length_m: m.passive_length_m,
            active_body: std::array::from_fn(|i| {
                body(m.active_mass_kg[i], m.active_inertia_kg_m2[i])
            }),
            passive_body: std::array::from_fn(|i| {
                body(m.passive_mass_kg[i], m.passive_inertia_kg_m2[i])
            }),
            platform_body: body(m.platform_mass_kg, m.platform_inertia_kg_m2),
        })
    }

    /// The validated manipulator.
    ///
    /// # Errors
    /// [`SimError::Manipulator`] naming what is wrong with the mechanism.
    pub fn manipulator(&self) -> Result<Manipulator, SimError> {
        Manipulator::new(self.manipulator_spec()?).map_err(SimError::Manipulator)
    }

    /// The run settings.
    pub fn settings(&self) -> RunSettings {
        let g = &self.integrator;
        RunSettings {
            integrator: match g.kind {
                IntegratorKind::Rk4 => Integrator::Rk4 { dt_s: g.dt_s },
                IntegratorKind::Dopri5 => Integrator::DormandPrince {
                    rtol: g.rtol,
                    atol: g.atol,
                    max_step_s: g.max_step_s,
                    first_step_s: g.first_step_s,
                    min_step_s: g.min_step_s,
                },
            },
            duration_s: self.run.duration_s,
            control: if self.run.control_rate_hz > 0.0 {
                ControlTiming::Sampled {
                    rate_hz: self.run.control_rate_hz,
                }
            } else {
                ControlTiming::Continuous
            },
            s_stop: self.run.s_stop,
            output_interval_s: g.output_interval_s,
            potential: self.potential_scale(),
            branch: rrr3_geometry::BranchOptions::default(),
        }
    }

    pub(super) fn potential_scale(&self) -> PotentialScale {
        match self.controller.potential {
            PotentialKind::Det => PotentialScale::DetJEtaPhi,
            PotentialKind::S => PotentialScale::S,
        }
    }

    /// The controller. For `planned` see [`Scenario::controller_with`]: without a plan it
    /// holds the start orientation.
    pub fn controller(&self) -> Box<dyn Controller> {
        self.controller_with(None)
    }

    /// The controller, with the orientation plan that `planned` follows ([`Scenario::build`]
    /// makes it from the corridor; ignored by the other kinds; `None`: hold the start α).
    pub fn controller_with(&self, plan: Option<AlphaPlan>) -> Box<dyn Controller> {
        let c = &self.controller;
        let gains = Gains {
            kp: c.kp,
            kv: c.kv.unwrap_or(2.0 * c.kp.sqrt()),
        };
        match c.kind {
            ControllerKind::Paper => Box::new(TaskPriority {
                gains,
                k_nm: c.k_nm,
                scale: self.potential_scale(),
                null_damping_per_s: c.null_damping_per_s.unwrap_or(0.0),
            }),
            ControllerKind::Barrier => Box::new(LogBarrier {
                gains,
                k_nm: c.k_nm,
                scale: self.potential_scale(),
                null_damping_per_s: c.null_damping_per_s.unwrap_or(BARRIER_NULL_DAMPING_PER_S),
            }),
            ControllerKind::Servo => Box::new(Servo {
                gains,
                k_nm: c.k_nm,
                alpha_rate_max_rad_s: c.alpha_rate_max_rad_s,
                scan_points: c.scan_points,
            }),
            ControllerKind::NoAvoidance => Box::new(MinimumNorm { gains }),
            ControllerKind::FixedOrientation => Box::new(FixedOrientation {
                gains,
                alpha_ref_rad: c.alpha_ref_rad.unwrap_or(self.start.alpha_rad),
            }),
            ControllerKind::Planned => Box::new(Planned {
                gains,
                plan: plan.unwrap_or_else(|| AlphaPlan::constant(self.start.alpha_rad)),
            }),
        }
    }

    /// The corridor options of this scenario (start α, `[corridor]`).
    pub fn corridor_options(&self) -> CorridorOptions {
        let k = &self.corridor;
        CorridorOptions {
            start_alpha_rad: self.start.alpha_rad,
            max_turn_rad_per_m: k.max_turn_rad_per_m,
            alpha_range_rad: k.alpha_range_rad.map(|[lo, hi]| (lo, hi)),
            path_samples: k.path_samples,
            alpha_samples: k.alpha_samples,
        }
    }

    /// The orientation corridor of this scenario's path, at its grid and checked at twice
    /// the resolution (`rrr3 corridor`).
    ///
    /// # Errors
    /// Validation errors, a bad path, [`SimError::Analysis`].
    pub fn corridor(&self, base_dir: &Path) -> Result<Corridor, SimError> {
        self.validate()?;
        Ok(rrr3_analysis::corridor(
            &self.manipulator()?,
            self.manipulator.working_mode,
            &self.reference(base_dir)?,
            &self.corridor_options(),
        )?)
    }

    /// The orientation corridor at this scenario's grid alone, without the check at twice
    /// the resolution: the `coarse` part of [`Scenario::corridor`], bit for bit, at a fifth of
    /// its cost (the design search scores designs by it).
    ///
    /// # Errors
    /// Validation errors, a bad path, [`SimError::Analysis`].
    pub fn corridor_grid(&self, base_dir: &Path) -> Result<CorridorGrid, SimError> {
        self.validate()?;
        Ok(corridor_grid(
            &self.manipulator()?,
            self.manipulator.working_mode,
            &self.reference(base_dir)?,
            &self.corridor_options(),
        )?)
    }

    /// Builds the simulation. `base_dir` resolves relative files.
    ///
    /// For the `planned` controller this computes the corridor at the scenario's grid and
    /// hands its smoothed profile to the controller as an [`AlphaPlan`]; without a corridor
    /// the simulation is built all the same, with [`Simulation::blocked`] set to
    /// [`crate::StopReason::NoCorridor`], so that the run records t = 0 and stops.
    ///
    /// # Errors
    /// Validation errors, an unreachable start pose ([`SimError::Geometry`]), a bad path.
    pub fn build(&self, base_dir: &Path) -> Result<Simulation, SimError> {
        self.validate()?;
        let manip = self.manipulator()?;
        let mode = self.manipulator.working_mode;
        let reference = self.reference(base_dir)?;
        let start_xy = self.start.position_m.unwrap_or_else(|| {
            let r = reference.at(0.0).r;
            [r[0], r[1]]
        });
        let pose = Pose {
            x_m: start_xy[0] + self.start.offset_m[0],
            y_m: start_xy[1] + self.start.offset_m[1],
            alpha_rad: self.start.alpha_rad + self.start.offset_alpha_rad,
        };
        let fixed_alpha = (self.controller.kind == ControllerKind::FixedOrientation).then(|| {
            self.controller
                .alpha_ref_rad
                .unwrap_or(self.start.alpha_rad)
        });
        let mut blocked = None;
        let mut plan = None;
        if self.controller.kind == ControllerKind::Planned {
            let grid = corridor_grid(&manip, mode, &reference, &self.corridor_options())?;
            if grid.feasible {
                plan = Some(plan_from_profile(&manip, mode, &reference, &grid)?.0);
            } else {
                let b = grid.bottleneck;
                blocked = Some(crate::StopReason::NoCorridor {
                    s_m: b.s_m,
                    t_s: b.t_s,
                    point_m: [b.x_m, b.y_m],
                    alpha_rad: b.alpha_rad,
                });
            }
        }
        let model = Model::new(manip.clone());
        let mut builder =
            Simulation::builder(model, self.controller_with(plan), reference, mode, pose)
                .theta_dot0(Vector3::from(self.start.theta_dot_rad_s))
                .settings(self.settings())
                .robustness(self.robustness());
        if let Some(a) = fixed_alpha {
            builder = builder.fixed_alpha(a);
        }
        if let Some(stop) = blocked {
            builder = builder.blocked(stop);
        }
        // The start configuration, as the builder finds it: an unreachable start pose is
        // reported before the plant's errors.
        let start = rrr3_geometry::inverse_kinematics(&manip, &pose, mode)?;
        if let Some(plant) = self.plant_manipulator()? {
            if plant_start(&plant, &start, mode).is_none() {
                return Err(range_err(
                    "plant.active_length_error_m",
                    "(these length errors)",
                    "a plant that can be assembled in the working mode at the start angles",
                ));
            }
            builder = builder.plant(Model::new(plant));
        }
        let sim = builder.build()?;
        Ok(sim)
    }
}
