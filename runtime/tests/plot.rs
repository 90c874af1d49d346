//! Plots: PNG and SVG files with rendered text, written atomically, and
//! errors as values.

mod io_support;

use std::path::{Path, PathBuf};

use io_support::{BrickRod, rk4};
use lagrangian_runtime::input::SwingFree;
use lagrangian_runtime::plot::{Figure, Panel, PlotError, Series};
use lagrangian_runtime::trajectory::Recorder;
use nalgebra::SVector;

/// Output directory kept after the run, so the pictures can be looked at.
fn out_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("plot-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn brick_rod_figure() -> Figure {
    let s = BrickRod::default();
    let input = SwingFree::builder(0.5).distance(3.0).build(&s).unwrap();
    let mut recorder = Recorder::new(&s, &input);
    rk4(
        &s,
        &input,
        SVector::zeros(),
        input.profile().end() + 2.0,
        2e-3,
        |x| {
            recorder.record(x).unwrap();
        },
    );
    let traj = recorder.finish();
    let t = traj.times();
    Figure::new("Brick-rod, swing-free manoeuvre")
        .panel(Panel::new("Brick").y_label("x [m]").series(Series::new(
            "x",
            t.clone(),
            traj.column(|r| r.q[0]),
        )))
        .panel(
            Panel::new("Rods")
                .y_label("angle [rad]")
                .series(Series::new("theta1", t.clone(), traj.column(|r| r.q[1])))
                .series(Series::new(
                    "theta2 + 0.01",
                    t.clone(),
                    traj.column(|r| r.q[2] + 0.01),
                )),
        )
        .panel(
            Panel::new("Thrust and energy balance")
                .y_label("N, J")
                .series(Series::new("f1", t.clone(), traj.column(|r| r.u[0])))
                .series(Series::new(
                    "balance ×1e10",
                    t,
                    traj.column(|r| r.energy_balance * 1e10),
                )),
        )
}

/// PNG and SVG files whose names are 250 bytes long: their temporary
/// names are short (they were the final name plus about 20 bytes, past the
/// file system's 255, and failed only once the figure was drawn).
#[test]
fn png_and_svg_with_250_byte_names() {
    let dir = out_dir("long-name");
    let stem = "x".repeat(246);
    let (png, svg) = (
        dir.join(format!("{stem}.png")),
        dir.join(format!("{stem}.svg")),
    );
    assert_eq!(png.file_name().unwrap().len(), 250);
    let figure = Figure::new("long names").panel(Panel::new("line").series(Series::new(
        "y",
        vec![0.0, 1.0, 2.0],
        vec![0.0, 1.0, 4.0],
    )));
    figure.save(&png, &svg).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, [format!("{stem}.png"), format!("{stem}.svg")]);
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn png_and_svg_with_text() {
    let dir = out_dir("brick-rod");
    let (png, svg) = (dir.join("brick_rod.png"), dir.join("brick_rod.svg"));
    let figure = brick_rod_figure();
    figure.save(&png, &svg).unwrap();
    println!("wrote {} and {}", png.display(), svg.display());

    // SVG: the text is there as text.
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"));
    for needle in [
        "Brick-rod, swing-free manoeuvre",
        "Rods",
        "angle [rad]",
        "theta2 + 0.01",
        "t [s]",
    ] {
        assert!(text.contains(needle), "SVG lacks {needle:?}");
    }

    // PNG: decodes to the figure's size, and is not blank: the title band
    // (white background, y < 50) holds dark glyph pixels from the font.
    let decoder = png::Decoder::new(std::fs::File::open(&png).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), figure.dimensions());
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let pixel = |x: u32, y: u32| {
        let i = ((y * info.width + x) * 3) as usize;
        (buf[i], buf[i + 1], buf[i + 2])
    };
    let dark_in_title = (0..50)
        .flat_map(|y| (0..info.width).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let (r, g, b) = pixel(x, y);
            u32::from(r) + u32::from(g) + u32::from(b) < 200
        })
        .count();
    println!("{dark_in_title} dark pixels in the title band");
    // A 30 px bold title of 31 characters inks well over a thousand pixels.
    assert!(dark_in_title > 1000, "{dark_in_title}");
    assert_eq!(pixel(2, 2), (255, 255, 255));

    // Only the two final files remain: the temporaries were renamed.
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["brick_rod.png", "brick_rod.svg"]);
}

#[test]
fn errors_are_values() {
    let dir = out_dir("errors");
    let empty = Figure::new("nothing");
    let err = empty.save_png(dir.join("a.png")).unwrap_err();
    assert!(matches!(err, PlotError::NoPanels { .. }), "{err}");

    let bad = Figure::new("bad").panel(Panel::new("p").series(Series::new(
        "s",
        vec![0.0, 1.0],
        vec![0.0],
    )));
    let err = bad.save_svg(dir.join("a.svg")).unwrap_err();
    assert_eq!(err.to_string(), "series `s` has 2 x values but 1 y values");

    let ok = Figure::new("ok").panel(Panel::new("p").series(Series::new(
        "s",
        vec![0.0, 1.0],
        vec![0.0, 1.0],
    )));
    let missing = dir.join("no-such-dir");
    let err = ok.save_png(missing.join("a.png")).unwrap_err();
    println!("{err}");
    assert!(err.to_string().contains(&*missing.to_string_lossy()));
    let err = ok
        .clone()
        .size(10, 10)
        .save_png(dir.join("a.png"))
        .unwrap_err();
    assert!(matches!(err, PlotError::TooSmall { .. }), "{err}");

    // Degenerate data (constant, NaN, empty series and panels) still draws.
    let odd = Figure::new("odd")
        .panel(Panel::new("constant").series(Series::new("c", vec![1.0, 1.0], vec![2.0, 2.0])))
        .panel(Panel::new("nan").series(Series::new("n", vec![0.0, 1.0], vec![f64::NAN, 1.0])))
        .panel(Panel::new("empty").series(Series::new("e", vec![], vec![])))
        .panel(Panel::new("no series"));
    odd.save(dir.join("odd.png"), dir.join("odd.svg")).unwrap();
    assert!(std::fs::metadata(dir.join("odd.png")).unwrap().len() > 0);
}

/// An energy balance at round-off level: the y ticks are labelled as numbers
/// sharing one power of ten, not as a column of `0.0` and `-0.0`.
#[test]
fn round_off_level_axis_has_readable_labels() {
    let dir = out_dir("small");
    let t: Vec<f64> = (0..=200).map(|i| f64::from(i) * 0.05).collect();
    let balance: Vec<f64> = t.iter().map(|t| 1.4e-12 * (1.3 * t).sin()).collect();
    let figure = Figure::new("balance").panel(
        Panel::new("Energy balance")
            .y_label("J")
            .series(Series::new("E − E₀ − W", t, balance)),
    );
    let svg = dir.join("balance.svg");
    figure.save_svg(&svg).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    let labels: Vec<&str> = text
        .split("</text>")
        .filter_map(|s| s.rsplit('>').next())
        .map(str::trim)
        .collect();
    println!("{labels:?}");
    // The range with its 5 % margins is about ±1.54e-12: a step of 0.5e-12.
    for label in [
        "-1.5e-12", "-1.0e-12", "-0.5e-12", "0", "0.5e-12", "1.0e-12", "1.5e-12",
    ] {
        assert!(labels.contains(&label), "no y tick labelled {label}");
    }
    assert!(!labels.contains(&"0.0") && !labels.contains(&"-0.0"));
    // The time axis keeps plain numbers.
    for label in ["2", "4", "10"] {
        assert!(labels.contains(&label), "no x tick labelled {label}");
    }
}
