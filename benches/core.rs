//! In-process speed of the pure core (issue 6), with criterion:
//!
//! * `step/<law>`: one guidance + observer step of each law (`adaptive`,
//!   `los`, `ilos`, `alos`), replaying the measurements that law saw in its
//!   own Section VI closed loop (autopilot vessel, dt = 0.01 s, 25 001
//!   steps, then `reset` and again), so the figure is the mean over a whole
//!   realistic run: transient and steady state, state committed every step.
//! * `preview/<law>`: the same computation at one fixed mid-transient state
//!   (t = 10 s), without committing: the bare arithmetic of one step.
//! * `scenario/<mode>`: the whole 250 s Section VI scenario at dt = 0.01 s
//!   (`sim::run_with`) with the `ideal` vessel (Remark 1, algebraic loop
//!   solved every step) and the `autopilot` vessel.
//! * `hull/advance_0.05s`: one 0.05 s guidance interval of the Otter's
//!   3-DOF hull and autopilot (5 RK4 sub-steps), on the references of its
//!   own closed loop; `hull/otter_route_300s`: the whole Otter scenario.
//!
//! ```text
//! cargo bench --bench core                 # everything
//! cargo bench --bench core -- step/        # a group
//! ```
//!
//! `bench/core.sh` runs this, checks the Python implementation of the same
//! step against Rust outputs and prints the Rust/Python ratios.

mod common;

use std::hint::black_box;
use std::time::Duration;

use adaptive_los_core::{AnyLaw, GuidanceLaw, HullSim, LawKind, Measurement, VesselState};
use adaptive_los_offline::{run, run_with, Sample, Scenario, VesselKind, OTTER_SCENARIO_YAML};
use criterion::{criterion_group, criterion_main, Criterion};

/// Section VI with `kind` and `vessel`.
fn scenario(kind: LawKind, vessel: VesselKind) -> Scenario {
    Scenario {
        vessel,
        ..Scenario::section_vi().with_law(kind)
    }
}

/// The closed-loop inputs of `kind` on Section VI (autopilot vessel).
fn recorded_inputs(kind: LawKind) -> Vec<(Measurement, f64)> {
    common::recorded(&scenario(kind, VesselKind::Autopilot))
}

/// The replay state of one law: its recorded inputs, the law, the next index.
type Replay = (Vec<(Measurement, f64)>, AnyLaw, usize);

/// Built on first use, so that a filtered run (`-- scenario/`, `--profile-time`)
/// does not pay for the other groups' set-up.
fn replay(kind: LawKind) -> Replay {
    let inputs = recorded_inputs(kind);
    let law = scenario(kind, VesselKind::Autopilot)
        .build_law()
        .expect("law");
    (inputs, law, 0)
}

fn bench_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    g.measurement_time(Duration::from_secs(5));
    for kind in LawKind::ALL {
        let mut state: Option<Replay> = None;
        g.bench_function(kind.name(), |b| {
            let (inputs, law, i) = state.get_or_insert_with(|| replay(kind));
            b.iter(|| {
                if *i == inputs.len() {
                    *i = 0;
                    law.reset();
                }
                let (m, dt) = &inputs[*i];
                *i += 1;
                black_box(law.step(black_box(m), black_box(*dt)))
            })
        });
    }
    g.finish();
}

fn bench_preview(c: &mut Criterion) {
    let mut g = c.benchmark_group("preview");
    g.measurement_time(Duration::from_secs(3));
    for kind in LawKind::ALL {
        let mut state: Option<(AnyLaw, Measurement, f64)> = None;
        g.bench_function(kind.name(), |b| {
            let (law, m, dt) = state.get_or_insert_with(|| {
                let (inputs, mut law, _) = replay(kind);
                // State after 10 s (1000 steps): still converging.
                for (m, dt) in &inputs[..1000] {
                    law.step(m, *dt).expect("step");
                }
                let (m, dt) = inputs[1000];
                (law, m, dt)
            });
            b.iter(|| black_box(law.preview(black_box(m), black_box(*dt))))
        });
    }
    g.finish();
}

fn bench_scenario(c: &mut Criterion) {
    let mut g = c.benchmark_group("scenario");
    g.sample_size(30);
    g.measurement_time(Duration::from_secs(10));
    for (name, vessel) in [
        ("ideal", VesselKind::Ideal),
        ("autopilot", VesselKind::Autopilot),
    ] {
        let sc = scenario(LawKind::Adaptive, vessel);
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut last = 0.0;
                run_with(black_box(&sc), |s| last = s.out.u_rd_m_s).expect("run");
                black_box(last)
            })
        });
    }
    g.finish();
}

/// The 3-DOF hull (issue 12): one guidance interval of the Otter and its
/// autopilot (`HullSim::advance` over dt = 0.05 s: five RK4 sub-steps of
/// 0.01 s on the 20-element stacked state), replaying the references the
/// paper's law gave it on the Otter route; and that whole 300 s route.
fn bench_hull(c: &mut Criterion) {
    let mut g = c.benchmark_group("hull");
    g.measurement_time(Duration::from_secs(5));
    let otter = Scenario::from_yaml(OTTER_SCENARIO_YAML).expect("otter scenario");
    let mut state: Option<(Vec<Sample>, HullSim, usize, VesselState)> = None;
    g.bench_function("advance_0.05s", |b| {
        let (samples, hull, i, st) = state.get_or_insert_with(|| {
            let samples = run(&otter).expect("otter run");
            let st = samples[0].vessel;
            (samples, otter.hull_sim().expect("hull"), 0, st)
        });
        let current = otter.current.velocity_ned_m_s();
        b.iter(|| {
            if *i == samples.len() {
                *i = 0;
                hull.reset();
                *st = samples[0].vessel;
            }
            let out = &samples[*i].out;
            *i += 1;
            hull.advance(
                black_box(st),
                current,
                black_box(out.psi_d_rad),
                black_box(out.u_rd_m_s),
                otter.dt_s,
            );
            black_box(st.ur_m_s)
        })
    });
    g.sample_size(30);
    g.measurement_time(Duration::from_secs(10));
    g.bench_function("otter_route_300s", |b| {
        b.iter(|| {
            let mut last = 0.0;
            run_with(black_box(&otter), |s| last = s.out.u_rd_m_s).expect("run");
            black_box(last)
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    bench_step,
    bench_preview,
    bench_scenario,
    bench_hull
);
criterion_main!(benches);
