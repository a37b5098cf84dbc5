//! The paper's Section VI run written as MCAP and read back: the messages
//! and topics a live recording has, the final estimate (1.000 m/s toward
//! -40 deg), and a figure page equal to the one `simulate` draws from the
//! run itself, series for series.

use std::path::Path;

use adaptive_los_bag::{figure_data, read_recording, McapRecorder, Topic};
use adaptive_los_offline::{run_with, Scenario};
use adaptive_los_report::plot::{self, DataSource, FigureData, FigureRecorder, FIGURE_SIZE};

/// The Section VI run as MCAP in `dir`, and the figure data `simulate`
/// records of it.
fn section_vi_mcap(dir: &Path) -> (std::path::PathBuf, FigureData, u64) {
    let s = Scenario::section_vi();
    let path = dir.join("section_vi.mcap");
    let mut rec = McapRecorder::create(&path, &s).unwrap();
    let mut fig = FigureRecorder::new(&s);
    let mut steps = 0u64;
    run_with(&s, |sample| {
        rec.write(sample).unwrap();
        fig.push(sample);
        steps += 1;
    })
    .unwrap();
    let summary = rec.finish().unwrap();
    assert_eq!(summary.messages, 10 * steps + 1);
    assert_eq!(summary.topics, Topic::ALL.len());
    assert!((summary.end_s - s.duration_s).abs() < 1e-9);
    (path, fig.finish(), steps)
}

/// The index in `ts` of the time nearest `t`, if within 1 us.
fn index_of(ts: &[f64], t: f64) -> Option<usize> {
    let i = ts.partition_point(|x| *x < t - 1e-6);
    (i < ts.len() && (ts[i] - t).abs() < 1e-6).then_some(i)
}

#[test]
fn section_vi_reads_back_as_it_ran() {
    let dir = tempfile::tempdir().unwrap();
    let (path, sim, steps) = section_vi_mcap(dir.path());
    assert_eq!(steps, 25_001, "250 s at dt = 0.01 s, both ends");
    let rec = read_recording(&path).unwrap();
    assert!(rec.warnings.is_empty(), "{:?}", rec.warnings);
    assert_eq!(rec.files, std::slice::from_ref(&path));
    assert_eq!(rec.messages, 10 * steps + 1);
    assert_eq!(rec.log_span_ns, (0, 250_000_000_000));
    assert!(!rec.outputs_enu);
    // Every topic, under /vessel, with the live type, one message a step
    // (the path once).
    assert_eq!(rec.topics.len(), Topic::ALL.len());
    for topic in Topic::ALL {
        let t = rec
            .topics
            .iter()
            .find(|t| t.used_as == Some(topic))
            .unwrap_or_else(|| panic!("{topic:?} not read"));
        assert_eq!(t.name, format!("/vessel/{}", topic.name()));
        assert_eq!(t.type_name, topic.type_name());
        let expected = if topic == Topic::Path { 1 } else { steps };
        assert_eq!(t.messages, expected, "{}", t.name);
        assert_eq!(t.note, None);
    }
    for series in [
        rec.position.len(),
        rec.heading.len(),
        rec.tracking_error.len(),
    ] {
        assert_eq!(series as u64, steps);
    }
    assert_eq!(rec.current_truth.len() as u64, steps);

    // The final estimate: Uc = 1 m/s toward -40 deg, within 1e-3.
    let speed = rec.current_speed.last().unwrap().value;
    let dir_deg = rec.current_direction.last().unwrap().value.to_degrees();
    println!("final Uc_hat = {speed:.6} m/s, beta_c_hat = {dir_deg:.5} deg");
    assert!((speed - 1.0).abs() < 1e-3, "Uc_hat = {speed}");
    assert!((dir_deg + 40.0).abs() < 1e-3, "beta_c_hat = {dir_deg}");
    let v = rec.current_velocity.last().unwrap();
    assert!((v.value[0].hypot(v.value[1]) - speed).abs() < 1e-12);
    assert_eq!(v.stamp_s, Some(250.0));
    let truth = rec.current_truth.last().unwrap().value;
    assert!((truth[0] - 40f64.to_radians().cos()).abs() < 1e-12);
    assert!((truth[1] + 40f64.to_radians().sin()).abs() < 1e-12);
    let te = rec.tracking_error.last().unwrap().value;
    assert!(te[0].abs() < 1e-2 && te[1].abs() < 1e-2, "xe, ye = {te:?}");
    assert_eq!(
        rec.path_ne.as_deref(),
        Some(&[[0.0, 0.0], [60.0, 200.0]][..])
    );

    // The figure page: the same numbers as the run's own, where both have
    // a point; the observer internals are not in the recording.
    let bag = figure_data(&rec).unwrap();
    assert_eq!(bag.source, DataSource::Recording);
    assert!(bag.t.len() <= plot::FIGURE_POINTS + 1 && bag.t.len() > 1000);
    assert_eq!(bag.t.last(), Some(&250.0));
    assert_eq!(bag.waypoints_ne, sim.waypoints_ne);
    let mut compared = 0;
    for (i, &t) in bag.t.iter().enumerate() {
        let Some(j) = index_of(&sim.t, t) else {
            continue;
        };
        compared += 1;
        let pairs: [(&str, &[f64], &[f64], f64); 13] = [
            ("xe", &bag.xe, &sim.xe, 1e-12),
            ("ye", &bag.ye, &sim.ye, 1e-12),
            ("ur", &bag.ur, &sim.ur, 1e-12),
            ("u_rd", &bag.u_rd, &sim.u_rd, 1e-12),
            ("psi", &bag.psi_deg, &sim.psi_deg, 1e-9),
            ("psi_d", &bag.psi_d_deg, &sim.psi_d_deg, 1e-9),
            ("Uc", &bag.uc, &sim.uc, 1e-12),
            ("Uc_hat", &bag.uc_hat, &sim.uc_hat, 1e-12),
            ("beta_c", &bag.beta_c_deg, &sim.beta_c_deg, 1e-9),
            ("beta_c_hat", &bag.beta_c_hat_deg, &sim.beta_c_hat_deg, 1e-9),
            ("north", &bag.north, &sim.north, 1e-12),
            ("east", &bag.east, &sim.east, 1e-12),
            (
                "particle north",
                &bag.particle_north,
                &sim.particle_north,
                1e-6,
            ),
        ];
        for (name, b, s, tol) in pairs {
            assert!(
                (b[i] - s[j]).abs() <= tol,
                "{name} at t = {t}: recording {} vs run {}",
                b[i],
                s[j]
            );
        }
        assert!((bag.particle_east[i] - sim.particle_east[j]).abs() < 1e-6);
        // The observer's theta estimates, from the published estimate on
        // the recorded path; the rest of its internals stay empty.
        for (name, b, s) in [
            ("theta_x", &bag.theta_x, &sim.theta_x),
            ("theta_y", &bag.theta_y, &sim.theta_y),
            ("theta_x_hat", &bag.theta_x_hat, &sim.theta_x_hat),
            ("theta_y_hat", &bag.theta_y_hat, &sim.theta_y_hat),
            (
                "theta_y_hat / Ur",
                &bag.theta_y_hat_over_ur,
                &sim.theta_y_hat_over_ur,
            ),
            ("beta", &bag.beta_deg, &sim.beta_deg),
            ("beta_r", &bag.beta_r_deg, &sim.beta_r_deg),
        ] {
            assert!(
                (b[i] - s[j]).abs() < 1e-9,
                "{name} at t = {t}: {} vs {}",
                b[i],
                s[j]
            );
        }
        assert!(bag.xe_hat[i].is_nan() && bag.ye_hat[i].is_nan() && bag.alpha_y[i].is_nan());
    }
    assert!(compared > 500, "only {compared} common times");

    // And it draws, whole, at the page's size.
    let png = dir.path().join("figures.png");
    let notes = adaptive_los_bag::figure_notes(&rec, &bag);
    assert!(
        notes.iter().any(|n| n.contains("Uc est. = 1.0000 m/s")),
        "{notes:?}"
    );
    let drawing = plot::write_figures(
        &png,
        &dir.path().join("figures.svg"),
        &bag,
        &adaptive_los_bag::figure_title(&rec),
        &notes,
    )
    .unwrap();
    assert!(drawing.clipped.is_empty(), "{:?}", drawing.clipped);
    let bytes = std::fs::read(&png).unwrap();
    let be = |r: std::ops::Range<usize>| u32::from_be_bytes(bytes[r].try_into().unwrap());
    assert_eq!(&bytes[12..16], b"IHDR");
    assert_eq!((be(16..20), be(20..24)), FIGURE_SIZE);
    let svg = std::fs::read_to_string(dir.path().join("figures.svg")).unwrap();
    assert!(svg.contains("not in the recording"));
    assert!(!svg.contains("not computed by this law"));
    let line = adaptive_los_bag::summary_line(&rec);
    assert!(
        line.contains("11 of 11 topics") && line.contains("250011 messages, 250.0 s"),
        "{line}"
    );
}

#[test]
fn a_rosbag2_folder_reads_its_listed_files() {
    let dir = tempfile::tempdir().unwrap();
    let s = Scenario {
        duration_s: 2.0,
        ..Scenario::section_vi()
    };
    let bag = dir.path().join("run");
    std::fs::create_dir(&bag).unwrap();
    let mut rec = McapRecorder::create(&bag.join("run_0.mcap"), &s).unwrap();
    run_with(&s, |sample| rec.write(sample).unwrap()).unwrap();
    rec.finish().unwrap();
    // Without metadata.yaml: every .mcap in the folder.
    assert_eq!(read_recording(&bag).unwrap().messages, 10 * 201 + 1);
    std::fs::write(
        bag.join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n  \
         relative_file_paths:\n    - run_0.mcap\n  compression_format: ''\n  compression_mode: ''\n",
    )
    .unwrap();
    let r = read_recording(&bag).unwrap();
    assert_eq!(r.files, [bag.join("run_0.mcap")]);
    assert_eq!(r.tracking_error.len(), 201);
}
