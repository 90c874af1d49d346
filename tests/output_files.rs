//! What the jobs promise about their output files
//! (`jobs/src/brick_rod/staging.rs`): all of a run's files or none, checked
//! before the simulation, one run per output directory, nothing left by an
//! interrupted run, and a manifest and the summary beside the files.

mod support;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use lagrangian_jobs::brick_rod::{self, AppError, Options, staging};
use lagrangian_jobs::thrust_sweep::{self, SweepOptions};
use support::Cleanup;

fn temp_path(tag: &str) -> PathBuf {
    support::temp_path("output_files", tag)
}

/// A short scenario (1 s, 101 rows) named `{stem}.toml` in a fresh directory.
fn scenario(stem: &str) -> (PathBuf, PathBuf) {
    let dir = temp_path("scenario");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{stem}.toml"));
    std::fs::write(
        &file,
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 0.5\nburn = 0.2\ncoast = 0.2\n\
         [simulation]\nt_end = 1.0\n",
    )
    .unwrap();
    (dir, file)
}

fn run(file: &Path, out: &Path) -> Result<brick_rod::Summary, AppError> {
    brick_rod::run(&Options {
        scenario: Some(file.to_path_buf()),
        out: out.to_path_buf(),
    })
}

/// Every entry of a directory with its contents (directories as `<dir>`).
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut entries: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let bytes = if e.path().is_dir() {
                b"<dir>".to_vec()
            } else {
                std::fs::read(e.path()).unwrap()
            };
            (e.file_name().to_string_lossy().into_owned(), bytes)
        })
        .collect();
    entries.sort();
    entries
}

fn names(dir: &Path) -> Vec<String> {
    snapshot(dir).into_iter().map(|(n, _)| n).collect()
}

/// A first run's files, then one of its names taken by a directory: the
/// second run is refused before it simulates, naming the directory, and
/// every earlier file is as it was (before the fix, six of seven files were
/// replaced and the run failed on the seventh).
#[test]
fn a_directory_at_a_target_name_is_refused_and_nothing_is_replaced() {
    let (dir, file) = scenario("taken");
    let out = temp_path("taken");
    let _cleanup = Cleanup(vec![dir, out.clone()]);
    run(&file, &out).unwrap_or_else(|e| panic!("{e}"));
    let svg = out.join("taken-energy.svg");
    std::fs::remove_file(&svg).unwrap();
    std::fs::create_dir(&svg).unwrap();
    let before = snapshot(&out);

    // The same names, with a step budget the run cannot finish in: an
    // output error (not a step-budget one) is a refusal before the run.
    std::fs::write(
        &file,
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 0.5\nburn = 0.2\ncoast = 0.2\n\
         [simulation]\nt_end = 1.0\nmax_steps = 1\n",
    )
    .unwrap();
    let e = run(&file, &out).unwrap_err();
    let message = e.to_string();
    eprintln!("{message}");
    assert!(matches!(e, AppError::Output(_)), "refused first: {message}");
    assert!(message.contains("taken-energy.svg"), "{message}");
    assert!(message.contains("is a directory"), "{message}");
    assert_eq!(snapshot(&out), before, "the previous set is untouched");
    // Into a free directory the same scenario gets as far as its run and
    // stops there: the budget does stop a run that reaches it.
    let free = temp_path("taken-free");
    let _cleanup_free = Cleanup(vec![free.clone()]);
    let e = run(&file, &free).unwrap_err();
    assert!(matches!(e, AppError::Simulation { .. }), "{e}");
}

/// Whether this process runs as root (`id -u` is 0).
fn is_root() -> bool {
    std::process::Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// An immutable file among the targets (`chattr +i`, which needs root and a
/// file system with the flag) is refused and the previous set kept. Ignored
/// by `cargo test`: `.ci/run` probes `chattr +i` and, where it works, runs it
/// with `--ignored` (then `chattr` failing fails the test); it says so where
/// it cannot.
#[test]
#[ignore = "needs root and a file system with chattr +i: .ci/run runs it where chattr works"]
fn an_immutable_target_is_refused_and_the_previous_set_is_kept() {
    if !is_root() {
        eprintln!("not root: `chattr +i` needs root, case not run");
        return;
    }
    let (dir, file) = scenario("frozen");
    let out = temp_path("frozen");
    let frozen = out.join("frozen-states.png");
    let _cleanup = Cleanup(vec![dir, out.clone()]);
    run(&file, &out).unwrap_or_else(|e| panic!("{e}"));
    let chattr = |flag: &str| {
        std::process::Command::new("chattr")
            .arg(flag)
            .arg(&frozen)
            .status()
            .is_ok_and(|s| s.success())
    };
    assert!(
        chattr("+i"),
        "root, yet `chattr +i {}` failed (a file system without the flag?)",
        frozen.display()
    );
    struct Unfreeze<F: Fn()>(F);
    impl<F: Fn()> Drop for Unfreeze<F> {
        fn drop(&mut self) {
            (self.0)();
        }
    }
    let _unfreeze = Unfreeze(|| {
        chattr("-i");
    });
    let before = snapshot(&out);
    let e = run(&file, &out).unwrap_err();
    let message = e.to_string();
    eprintln!("{message}");
    assert!(message.contains("frozen-states.png"), "{message}");
    assert!(message.contains("immutable"), "{message}");
    assert_eq!(snapshot(&out), before);
}

/// A run into a directory whose lock another process holds is refused at
/// once, with a message that says so (before the fix both ran and the
/// directory could end with files of both).
#[test]
fn a_second_run_into_the_same_directory_is_refused() {
    let (dir, file) = scenario("locked");
    let out = temp_path("locked");
    let _cleanup = Cleanup(vec![dir, out.clone()]);
    std::fs::create_dir_all(&out).unwrap();
    let lock_path = out.join(staging::LOCK_FILE);
    std::fs::write(&lock_path, "4242").unwrap();
    let holder = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(&lock_path)
        .unwrap();
    holder.try_lock().unwrap();

    let e = run(&file, &out).unwrap_err();
    let message = e.to_string();
    eprintln!("{message}");
    assert!(message.contains("another run (process 4242)"), "{message}");
    assert!(message.contains(&out.display().to_string()), "{message}");
    assert_eq!(names(&out), vec![staging::LOCK_FILE.to_string()]);

    // The thrust sweep takes the same lock.
    let e = thrust_sweep::run(&sweep_options(&out), || {}).unwrap_err();
    assert!(e.to_string().contains("another run"), "{e}");

    drop(holder);
    run(&file, &out).unwrap_or_else(|e| panic!("{e}"));
    assert!(!out.join(staging::LOCK_FILE).exists(), "the lock file goes");
}

/// Staging directories left by killed runs are removed by the next run; one
/// whose commit was cut short is rolled back first (the previous file is
/// back, the half-placed new one gone).
#[test]
fn stale_staging_directories_are_cleaned_at_start() {
    let (dir, file) = scenario("stale");
    let out = temp_path("stale");
    let _cleanup = Cleanup(vec![dir, out.clone()]);
    let legacy = out.join(".brick_rod-staging-999999-1");
    std::fs::create_dir_all(&legacy).unwrap();
    std::fs::write(legacy.join("partial.csv"), "t,x\n0,0\n").unwrap();
    // A cut-short commit of `a.csv` (moved aside, new one placed) and
    // `b.csv` (moved aside, new one still staged).
    let cut = out.join(format!("{}999999-2", staging::STAGING_PREFIX));
    std::fs::create_dir_all(cut.join("previous")).unwrap();
    std::fs::write(cut.join("journal"), "f0.csv/a.csv\nf1.csv/b.csv\n").unwrap();
    std::fs::write(cut.join("previous/a.csv"), "old a").unwrap();
    std::fs::write(out.join("a.csv"), "new a").unwrap();
    std::fs::write(cut.join("previous/b.csv"), "old b").unwrap();
    std::fs::write(cut.join("f1.csv"), "new b").unwrap();
    std::fs::write(out.join("c.csv"), "not the run's").unwrap();

    run(&file, &out).unwrap_or_else(|e| panic!("{e}"));
    let listing = names(&out);
    assert!(listing.iter().all(|n| !n.starts_with('.')), "{listing:?}");
    assert_eq!(std::fs::read_to_string(out.join("a.csv")).unwrap(), "old a");
    assert_eq!(std::fs::read_to_string(out.join("b.csv")).unwrap(), "old b");
    assert_eq!(
        std::fs::read_to_string(out.join("c.csv")).unwrap(),
        "not the run's"
    );
}

/// The child of [`sigint_removes_the_staging_directory`] (that test, run
/// again by the parent with `OUTPUT_FILES_SIGINT_OUT` set): a run long
/// enough to be interrupted, into the directory the parent names.
#[cfg(unix)]
fn sigint_child(out: std::ffi::OsString) -> ! {
    let dir = PathBuf::from(std::env::var_os("OUTPUT_FILES_SIGINT_DIR").unwrap());
    let file = dir.join("long.toml");
    std::fs::write(
        &file,
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 0.5\nburn = 0.2\ncoast = 0.2\n\
         [simulation]\nt_end = 100000.0\noutput_dt = 0.1\nmax_steps = 1000000000\n",
    )
    .unwrap();
    let _ = run(&file, Path::new(&out));
    panic!("the run should have been interrupted");
}

/// SIGINT and SIGTERM remove the staging directory and end the process as
/// the signal would (before the fix the staging directory, with a partial
/// CSV, stayed for ever).
#[cfg(unix)]
#[test]
fn sigint_removes_the_staging_directory() {
    use std::os::unix::process::ExitStatusExt;
    if let Some(out) = std::env::var_os("OUTPUT_FILES_SIGINT_OUT") {
        sigint_child(out);
    }
    for (signal, number) in [("INT", 2), ("TERM", 15)] {
        let out = temp_path("signal");
        let dir = temp_path("signal-scenario");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(out.join("keep.txt"), "not ours").unwrap();
        let _cleanup = Cleanup(vec![out.clone(), dir.clone()]);
        let mut child = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "sigint_removes_the_staging_directory",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("OUTPUT_FILES_SIGINT_OUT", &out)
            .env("OUTPUT_FILES_SIGINT_DIR", &dir)
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // Wait until the run streams into its staging directory.
        let started = Instant::now();
        let staged = loop {
            let found = names(&out)
                .into_iter()
                .find(|n| n.starts_with(staging::STAGING_PREFIX));
            if let Some(name) = found {
                let csv = std::fs::read_dir(out.join(&name))
                    .map(|d| d.count() > 0)
                    .unwrap_or(false);
                if csv {
                    break name;
                }
            }
            assert!(
                started.elapsed() < Duration::from_secs(60),
                "no staging directory"
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        std::thread::sleep(Duration::from_millis(200));
        let killed = std::process::Command::new("kill")
            .arg(format!("-{signal}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(number), "{status:?}");
        assert_eq!(
            names(&out),
            vec!["keep.txt".to_string()],
            "{staged} and the lock were removed on SIG{signal}"
        );
    }
}

/// The manifest says which run wrote which files, and the summary table is
/// written beside them (before, only the terminal had it).
#[test]
fn manifest_and_summary_are_written_with_the_files() {
    let (dir, file) = scenario("listed");
    let out = temp_path("listed");
    let _cleanup = Cleanup(vec![dir, out.clone()]);
    let summary = run(&file, &out).unwrap_or_else(|e| panic!("{e}"));
    let manifest = std::fs::read_to_string(out.join("listed-manifest.toml")).unwrap();
    eprintln!("{manifest}");
    let value = |key: &str| -> String {
        let line = manifest
            .lines()
            .find(|l| l.starts_with(&format!("{key} = ")))
            .unwrap_or_else(|| panic!("no `{key}` in\n{manifest}"));
        line[key.len() + 3..].trim_matches('"').to_owned()
    };
    assert_eq!(value("job"), "brick_rod");
    assert_eq!(value("scenario"), file.display().to_string());
    let hash = value("scenario_fnv1a64");
    assert_eq!(hash.len(), 16);
    let written = value("written_at");
    assert!(
        written.starts_with("20") && written.ends_with('Z'),
        "{written}"
    );
    let files: Vec<&str> = manifest
        .lines()
        .filter_map(|l| l.strip_prefix("name = "))
        .map(|n| n.trim_matches('"'))
        .collect();
    let listed: Vec<String> = summary
        .files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(files, listed);
    let csv_len = std::fs::metadata(out.join("listed.csv")).unwrap().len();
    assert!(
        manifest.contains(&format!("name = \"listed.csv\"\nbytes = {csv_len}\n")),
        "{manifest}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("listed-summary.txt")).unwrap(),
        summary.to_string()
    );
    let mut expected = listed.clone();
    expected.sort();
    assert_eq!(names(&out), expected);

    // Another scenario's text: another hash.
    std::fs::write(
        &file,
        std::fs::read_to_string(&file).unwrap() + "output_dt = 0.02\n",
    )
    .unwrap();
    run(&file, &out).unwrap_or_else(|e| panic!("{e}"));
    let again = std::fs::read_to_string(out.join("listed-manifest.toml")).unwrap();
    assert!(!again.contains(&hash), "{again}");
}

/// A scenario stem that makes an output name longer than a file name may be
/// (240 + "-model-error.png" = 256 bytes) is refused before the simulation,
/// with nothing created; one of 230 (246 bytes) runs, its temporary names
/// being short (before, it was refused after the whole simulation, by a
/// temporary name 20 bytes longer than the final one).
#[test]
fn long_scenario_names_run_or_are_refused_before_the_run() {
    let (dir, file) = scenario(&"s".repeat(240));
    let out = temp_path("long-name");
    let _cleanup = Cleanup(vec![dir, out.clone()]);
    let e = run(&file, &out).unwrap_err();
    let message = e.to_string();
    eprintln!("{message}");
    assert!(message.contains("more than the 255"), "{message}");
    assert!(message.contains("-model-error.png"), "{message}");
    assert!(!out.exists());

    let (dir, file) = scenario(&"s".repeat(230));
    let out = temp_path("long-name-ok");
    let _cleanup = Cleanup(vec![dir, out.clone()]);
    let summary = run(&file, &out).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(names(&out).len(), summary.files.len());
}

fn sweep_options(out: &Path) -> SweepOptions {
    SweepOptions {
        out: out.to_path_buf(),
        points: 2,
        min_thrust: 0.05,
        max_thrust: 0.1,
        distances: vec![2.0],
    }
}

/// The sweep's files are one set too: a directory at one of its names
/// keeps the previous CSV (before, the CSV was replaced and the plot failed).
#[test]
fn the_sweep_keeps_its_previous_set_when_a_name_is_taken() {
    let out = temp_path("sweep-set");
    let _cleanup = Cleanup(vec![out.clone()]);
    let report = thrust_sweep::run(&sweep_options(&out), || {}).unwrap();
    assert_eq!(report.files.len(), thrust_sweep::FILES.len());
    let mut expected: Vec<String> = thrust_sweep::FILES.map(String::from).to_vec();
    expected.sort();
    assert_eq!(names(&out), expected);
    std::fs::remove_file(out.join("thrust-sweep.svg")).unwrap();
    std::fs::create_dir(out.join("thrust-sweep.svg")).unwrap();
    let before = snapshot(&out);
    let mut options = sweep_options(&out);
    options.max_thrust = 0.2;
    let e = thrust_sweep::run(&options, || {}).unwrap_err();
    eprintln!("{e}");
    assert!(e.to_string().contains("thrust-sweep.svg"), "{e}");
    assert_eq!(snapshot(&out), before);
}

/// `--out` naming a file is refused before the sweep, as a sentence with the
/// path (before: after the whole sweep, Debug-formatted, without the path).
#[test]
fn the_sweep_refuses_an_out_that_is_a_file_before_sweeping() {
    let dir = temp_path("sweep-file");
    std::fs::create_dir_all(&dir).unwrap();
    let _cleanup = Cleanup(vec![dir.clone()]);
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let mut options = sweep_options(&file);
    options.points = 200;
    let ticks = std::sync::atomic::AtomicUsize::new(0);
    let e = thrust_sweep::run(&options, || {
        ticks.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap_err();
    let message = e.to_string();
    eprintln!("{message}");
    assert_eq!(ticks.into_inner(), 0, "no point was run");
    assert!(message.contains(&file.display().to_string()), "{message}");
    assert!(message.starts_with("output files: "), "{message}");
}
