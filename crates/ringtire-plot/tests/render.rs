//! Rendering tests: files exist, PNG has the documented size, the series' colour is drawn where the
//! data are, text is rendered (font embedded), and bad input gives a named error.

use std::path::Path;

use ringtire_plot::{
    CHART_SIZE, Chart, PANEL_SIZE, PlotError, Series, Style, save, save_grid, series_color,
};

fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "plotters writes RGB8");
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn count_color(px: &[u8], c: (u8, u8, u8)) -> usize {
    px.chunks_exact(3)
        .filter(|p| (p[0], p[1], p[2]) == c)
        .count()
}

fn sine_chart() -> Chart {
    let pts = (0..200)
        .map(|i| (i as f64 * 0.01, (i as f64 * 0.05).sin()))
        .collect();
    Chart {
        title: "sine".into(),
        x_label: "time [s]".into(),
        y_label: "force [N]".into(),
        series: vec![Series::new("Fz", pts, Style::Line)],
        vlines: vec![(1.0, "mark".into())],
        ..Chart::default()
    }
}

#[test]
fn save_writes_png_and_svg_of_documented_size() {
    let dir = tempfile::tempdir().unwrap();
    let files = save(&sine_chart(), &dir.path().join("sub/sine")).unwrap();
    assert_eq!(files.len(), 2);
    assert!(files[0].ends_with("sub/sine.png") && files[1].ends_with("sub/sine.svg"));
    let (w, h, px) = decode(&files[0]);
    assert_eq!((w, h), CHART_SIZE);
    // A 2 px line over ~2 s of a 960 px wide plot covers hundreds of pixels in the series colour.
    let drawn = count_color(&px, series_color(0));
    assert!(drawn > 300, "series colour pixels: {drawn}");
    let svg = std::fs::read_to_string(&files[1]).unwrap();
    for needle in ["<svg", "sine", "time [s]", "force [N]", "Fz", "mark"] {
        assert!(svg.contains(needle), "svg lacks {needle}");
    }
}

#[test]
fn title_text_is_rasterised_with_embedded_font() {
    let dir = tempfile::tempdir().unwrap();
    let mut with = sine_chart();
    with.title = "A long title WWWWWWWWWWWW".into();
    let mut without = sine_chart();
    without.title = String::new();
    let a = save(&with, &dir.path().join("a")).unwrap();
    let b = save(&without, &dir.path().join("b")).unwrap();
    let (_, _, pa) = decode(&a[0]);
    let (_, _, pb) = decode(&b[0]);
    // Top 30 rows hold the caption only: dark pixels there exist only when text was drawn.
    let top = |px: &[u8]| {
        px[..(CHART_SIZE.0 as usize * 30 * 3)]
            .chunks_exact(3)
            .filter(|p| p[0] < 100)
            .count()
    };
    assert!(top(&pa) > 200, "caption pixels {}", top(&pa));
    assert!(top(&pb) < 20);
}

#[test]
fn log_y_skips_nonpositive_and_points_style_draws_markers() {
    let dir = tempfile::tempdir().unwrap();
    let pts = vec![
        (1.0, 1e-6),
        (2.0, 0.0),
        (3.0, -1.0),
        (4.0, 1e-3),
        (5.0, f64::NAN),
    ];
    let chart = Chart {
        title: "log".into(),
        x_label: "f [Hz]".into(),
        y_label: "|H| [m/N]".into(),
        log_y: true,
        series: vec![Series::new("", pts, Style::Points)],
        ..Chart::default()
    };
    let files = save(&chart, &dir.path().join("log")).unwrap();
    let (_, _, px) = decode(&files[0]);
    // Two radius-3 filled circles: roughly 2 * 29 pixels.
    let n = count_color(&px, series_color(0));
    assert!((30..=120).contains(&n), "marker pixels {n}");
}

#[test]
fn grid_has_cols_by_rows_panels() {
    let dir = tempfile::tempdir().unwrap();
    let charts = vec![sine_chart(), sine_chart(), sine_chart()];
    let files = save_grid(&charts, 2, &dir.path().join("grid.png")).unwrap();
    let (w, h, _) = decode(&files[0]);
    assert_eq!((w, h), (2 * PANEL_SIZE.0, 2 * PANEL_SIZE.1));
}

#[test]
fn bad_input_gives_named_errors() {
    let dir = tempfile::tempdir().unwrap();
    let mut empty = sine_chart();
    empty.title = "empty one".into();
    empty.series[0].points = vec![(f64::NAN, 1.0)];
    let e = save(&empty, &dir.path().join("e")).unwrap_err();
    assert!(matches!(e, PlotError::NoData { .. }));
    assert!(e.to_string().contains("empty one"));
    assert!(
        !dir.path().join("e.png").exists(),
        "nothing written on error"
    );

    let e = save_grid(&[sine_chart()], 0, &dir.path().join("g")).unwrap_err();
    assert!(matches!(e, PlotError::Grid(_)));
    let e = save_grid(&[], 1, &dir.path().join("g")).unwrap_err();
    assert!(matches!(e, PlotError::Grid(_)));

    // A regular file where a directory is needed.
    std::fs::write(dir.path().join("file"), b"x").unwrap();
    let e = save(&sine_chart(), &dir.path().join("file/sub/x")).unwrap_err();
    assert!(matches!(e, PlotError::CreateDir { .. }), "{e}");
    assert!(e.to_string().contains("file"));
}

/// Every file in `dir` (names), sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_plot_path_that_is_not_a_file_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    // A folder given as the plot path: `<folder>.png` next to it would be a file nobody asked for.
    std::fs::create_dir(dir.path().join("figs")).unwrap();
    let e = save(&sine_chart(), &dir.path().join("figs")).unwrap_err();
    assert!(matches!(e, PlotError::NotAFile { .. }), "{e}");
    assert!(e.to_string().contains("figs"), "{e}");
    // A path ending in a separator names a folder.
    let slash = format!("{}/new/", dir.path().display());
    let e = save(&sine_chart(), Path::new(&slash)).unwrap_err();
    assert!(matches!(e, PlotError::NotAFile { .. }), "{e}");
    // A target that exists as a folder.
    std::fs::create_dir(dir.path().join("x.svg")).unwrap();
    let e = save(&sine_chart(), &dir.path().join("x")).unwrap_err();
    assert!(matches!(e, PlotError::NotAFile { .. }), "{e}");
    assert!(e.to_string().contains("x.svg"), "{e}");
    assert_eq!(
        listing(dir.path()),
        ["figs", "x.svg"],
        "nothing else written"
    );

    // A device: /dev/full would otherwise become /dev/full.png and /dev/full.svg.
    if Path::new("/dev/full").exists() {
        let e = save(&sine_chart(), Path::new("/dev/full")).unwrap_err();
        assert!(matches!(e, PlotError::NotAFile { .. }), "{e}");
        assert!(e.to_string().contains("/dev/full"), "{e}");
        assert!(!Path::new("/dev/full.png").exists());
        assert!(!Path::new("/dev/full.svg").exists());
    }
}

#[test]
fn a_plot_path_in_an_unwritable_folder_is_an_error_naming_it() {
    // /proc refuses new files even to root, where a permission bit would not.
    if !Path::new("/proc/self").exists() {
        return;
    }
    let e = save(&sine_chart(), Path::new("/proc/ringtire-plot-test")).unwrap_err();
    assert!(matches!(e, PlotError::Backend { .. }), "{e}");
    assert!(
        e.to_string().contains("/proc/ringtire-plot-test.png"),
        "{e}"
    );
    assert!(!Path::new("/proc/ringtire-plot-test.png").exists());
}

#[test]
fn an_existing_regular_file_is_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.png"), b"old").unwrap();
    let files = save(&sine_chart(), &dir.path().join("m")).unwrap();
    assert_eq!(decode(&files[0]).0, CHART_SIZE.0);
}
