//! Every figure shows all of its data: no series runs outside its panel's
//! axes (plotters would clip it without a word). Each figure is drawn from
//! a real run, the one its command makes by default where that is cheap.

use adaptive_los_core::LawKind;
use adaptive_los_offline::{Scenario, VesselKind, OTTER_SCENARIO_YAML};
use adaptive_los_report::plot::{self, Drawing, FigureRecorder, HullRecorder};
use adaptive_los_studies::compare;
use adaptive_los_studies::montecarlo::{self, McConfig, McRanges};
use adaptive_los_studies::sideslip;

fn assert_whole(what: &str, d: &Drawing) {
    assert!(d.shows_everything(), "{what} clips data: {:?}", d.clipped);
}

/// The paper's scenario on the Otter (`simulate --vessel otter`): the hull
/// cannot make Ut = 5 m/s, so it ends far from the route's waypoints; the
/// trajectory panel used to stop at the route's extent (155 m East of the
/// 330 m the vessel made).
#[test]
fn hull_figure_shows_the_whole_track_of_a_vessel_that_leaves_the_route() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = Scenario::section_vi();
    s.vessel = VesselKind::Otter;
    s.dt_s = 0.05;
    let thrusters = s.hull_sim().unwrap().model().params().thrusters.len();
    let mut rec = HullRecorder::new(&s, thrusters);
    let mut page = FigureRecorder::new(&s);
    adaptive_los_offline::run_with(&s, |x| {
        rec.push(x);
        page.push(x);
    })
    .unwrap();
    let data = rec.finish();
    // The case the figure must cover: the track goes past the route's end.
    let route_east = s
        .waypoints_ned
        .iter()
        .map(|w| w[1])
        .fold(f64::MIN, f64::max);
    let track_east = data.east.iter().copied().fold(f64::MIN, f64::max);
    assert!(
        track_east > route_east + 50.0,
        "{track_east} vs {route_east}"
    );
    let d = plot::write_hull_png(&dir.path().join("hull.png"), &data, "hull").unwrap();
    assert_whole("hull.png", &d);
    let d = plot::write_figures(
        &dir.path().join("f.png"),
        &dir.path().join("f.svg"),
        &page.finish(),
        "otter",
        &[],
    )
    .unwrap();
    assert_whole("figures.png (Otter)", &d);
}

#[test]
fn figure_page_and_comparison_of_section_vi_show_everything() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = Scenario::section_vi();
    s.dt_s = 0.05;
    for law in LawKind::ALL {
        let s = s.clone().with_law(law);
        let mut rec = FigureRecorder::new(&s);
        adaptive_los_offline::run_with(&s, |x| rec.push(x)).unwrap();
        let d = plot::write_figures(
            &dir.path().join("f.png"),
            &dir.path().join("f.svg"),
            &rec.finish(),
            law.name(),
            &[],
        )
        .unwrap();
        assert_whole(&format!("figures.png ({})", law.name()), &d);
    }
    let runs = compare::compare(&s).unwrap();
    let d = plot::write_comparison_png(&dir.path().join("c.png"), &runs, &s, "c").unwrap();
    assert_whole("comparison.png", &d);
}

#[test]
fn sideslip_figure_of_the_otter_route_shows_everything() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = Scenario::from_yaml(OTTER_SCENARIO_YAML).unwrap();
    s.duration_s = 120.0;
    let runs = sideslip::ablation(&s).unwrap();
    let d = plot::write_sideslip_png(&dir.path().join("s.png"), &runs, &s, "s").unwrap();
    assert_whole("sideslip.png", &d);
}

#[test]
fn monte_carlo_map_shows_every_run_and_both_limits() {
    let dir = tempfile::tempdir().unwrap();
    let mut base = Scenario::section_vi();
    base.dt_s = 0.1;
    base.duration_s = 40.0;
    montecarlo::default_surge_limits(&mut base);
    let cfg = McConfig {
        runs: 8,
        seed: 7,
        base,
        ranges: McRanges {
            max_current_fraction: 0.9,
            hold_s: 5.0,
            ..McRanges::default()
        },
    };
    let runs = montecarlo::run_all(&cfg, &|| {}).unwrap();
    let summary = montecarlo::summarize(&cfg, &runs);
    let d = plot::write_map_png(&dir.path().join("m.png"), &runs, &summary).unwrap();
    assert_whole("map.png", &d);
}
