//! A long run's CSV is read back in bounded memory (issue 10): [`RunData::read_dir`] keeps an
//! evenly strided subset of at most about `2 · READ_DIR_MAX_RECORDS` records, with the first
//! and the last.

use rrr3_plot::{READ_DIR_MAX_RECORDS, RunData};
use rrr3_sim::{Scenario, write_csv};

#[test]
fn read_dir_decimates_a_long_csv_and_keeps_both_ends() {
    // Every step of 3 s at dt = 1e-4: 30 001 records, three times the bound.
    let mut sc = Scenario::paper();
    sc.controller.kind = rrr3_sim::ControllerKind::Barrier;
    sc.run.duration_s = 3.0;
    sc.integrator.output_interval_s = 1e-4;
    let run = sc.build(std::path::Path::new(".")).unwrap().run();
    assert_eq!(run.records.len(), 30_001);
    let dir = std::env::temp_dir().join(format!("rrr3-plot-long-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_csv(&dir.join("timeseries.csv"), &run.records).unwrap();
    let back = RunData::read_dir(&dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);

    let n = back.records.len();
    assert!(
        (READ_DIR_MAX_RECORDS / 2..=2 * READ_DIR_MAX_RECORDS + 1).contains(&n),
        "{n} records read"
    );
    assert_eq!(back.records[0].t_s, 0.0);
    assert_eq!(back.records[n - 1].t_s, run.records.last().unwrap().t_s);
    // Evenly strided (a power of two), apart from the last.
    let stride = back.records[1].t_s / 1e-4;
    for w in back.records[..n - 1].windows(2) {
        assert!(((w[1].t_s - w[0].t_s) / 1e-4 - stride).abs() < 1e-6);
    }
    // The values are those written.
    let k = (back.records[n / 2].t_s / 1e-4).round() as usize;
    assert_eq!(
        back.records[n / 2].config.alpha,
        run.records[k].config.alpha
    );

    // A short CSV is read whole.
    let text = {
        let mut sc = Scenario::paper();
        sc.run.duration_s = 0.05;
        let r = sc.build(std::path::Path::new(".")).unwrap().run();
        let f = std::env::temp_dir().join(format!("rrr3-plot-short-{}.csv", std::process::id()));
        write_csv(&f, &r.records).unwrap();
        let t = std::fs::read_to_string(&f).unwrap();
        let _ = std::fs::remove_file(&f);
        (t, r.records.len())
    };
    let all = RunData::records_from_csv(&text.0, "short.csv").unwrap();
    assert_eq!(all.len(), text.1);
}
