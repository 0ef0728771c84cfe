//! Everyday conventions of the command line: version, completions, man page, quiet/verbose,
//! one `error:` prefix, results on stdout and status on stderr, `check --json`.

use crate::util::*;

fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn version_names_the_package_version_and_the_commit() {
    let o = run(&["--version"]);
    assert!(o.status.success());
    let out = stdout(&o);
    assert!(
        out.starts_with(&format!("nimbus {} (commit ", env!("CARGO_PKG_VERSION"))),
        "{out}"
    );
    // A hex commit when built from a git checkout, `unknown` otherwise.
    let commit = out.trim().rsplit(' ').next().unwrap().trim_end_matches(')');
    assert!(
        commit == "unknown" || (commit.len() >= 7 && commit.chars().all(|c| c.is_ascii_hexdigit())),
        "{out}"
    );
}

#[test]
fn completions_for_every_shell_and_the_man_page() {
    for (shell, marker) in [
        ("bash", "complete -F _nimbus"),
        ("zsh", "#compdef nimbus"),
        ("fish", "complete -c nimbus"),
        ("powershell", "Register-ArgumentCompleter"),
    ] {
        let o = run(&["completions", shell]);
        assert!(o.status.success(), "{shell}: {}", stderr(&o));
        let out = stdout(&o);
        assert!(out.contains(marker), "{shell} script lacks {marker}");
        // The subcommands are completed.
        assert!(out.contains("segment") && out.contains("render"), "{shell}");
    }
    let o = run(&["completions", "tcsh"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["man"]);
    assert!(o.status.success());
    let man = stdout(&o);
    assert!(
        man.contains(".TH nimbus 1"),
        "{}",
        &man[..man.len().min(300)]
    );
    assert!(man.contains("render") && man.contains("\\-\\-quiet"));
}

#[test]
fn quiet_prints_nothing_and_verbose_adds_timings() {
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("scenes/stratus.ron");
    let out = dir.path().join("o");
    let args = ["--frame", "3", "--size", "64x32", "--iterations", "2e4"];
    let mut quiet = vec![
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    quiet.extend_from_slice(&args);
    let mut verbose = quiet.clone();
    quiet.push("--quiet");
    verbose.push("--verbose");
    let normal: Vec<&str> = quiet[..quiet.len() - 1].to_vec();

    let o = run(&normal);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), "", "render's status belongs on stderr");
    assert!(stderr(&o).contains("wrote "), "{}", stderr(&o));
    assert!(
        !stderr(&o).contains("s wall"),
        "timings only with --verbose"
    );

    let o = run(&quiet);
    assert!(o.status.success());
    assert_eq!((stdout(&o).as_str(), stderr(&o).as_str()), ("", ""));

    let o = run(&verbose);
    assert!(o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("s wall") && err.contains("frame 3: chaos game"),
        "{err}"
    );

    // -q before the subcommand too, and check's result stays on stdout with --quiet.
    let o = run(&["-q", "check", scene.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(stdout(&o).contains(": ok"));
    // The verdict only: the summary is for the normal level.
    assert_eq!(stdout(&o).lines().count(), 1, "{}", stdout(&o));
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    let o = run(&[
        "render",
        "--quiet",
        "--verbose",
        scene.to_str().unwrap(),
        "-o",
        "x",
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--quiet and --verbose exclude each other"
    );
}

#[test]
fn every_error_starts_with_the_same_prefix() {
    let dir = tempfile::tempdir().unwrap();
    let bad = write(dir.path(), "bad.ron", "Scene(\n  rendr: (),\n)\n");
    let o = run(&["check", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).starts_with("error: "), "{}", stderr(&o));
    let o = run(&["check", dir.path().join("missing.ron").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).starts_with("error: "), "{}", stderr(&o));
}

#[test]
fn check_json_on_an_invalid_scene_prints_diagnostics() {
    let dir = tempfile::tempdir().unwrap();
    let bad = write(
        dir.path(),
        "bad.ron",
        "Scene(\n  rendr: (),\n  curves: [],\n)\n",
    );
    let o = run(&["check", "--json", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(v["ok"], false);
    let d = &v["diagnostics"][0];
    assert_eq!(d["severity"], "error");
    assert_eq!(d["file"], bad.display().to_string());
    assert_eq!(
        (d["line"].as_u64(), d["column"].as_u64()),
        (Some(2), Some(3))
    );
    assert_eq!(
        (d["end_line"].as_u64(), d["end_column"].as_u64()),
        (Some(2), Some(8))
    );
    assert!(d["message"].as_str().unwrap().contains("rendr"), "{d}");
    assert_eq!(d["help"], "did you mean `render`?");
    // A file that cannot be read: a diagnostic without a position.
    let missing = dir.path().join("missing.ron");
    let o = run(&["check", "--json", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["ok"], false);
    assert!(v["diagnostics"][0]["line"].is_null());
    assert!(
        v["diagnostics"][0]["message"]
            .as_str()
            .unwrap()
            .contains("cannot read")
    );
}

/// A collinear curve with P1 beyond P2, animated over 5 frames: the least-squares warning
/// holds in every frame.
const COLLINEAR: &str = r#"(name: "flat", keyframes: [
        (time: 0, p0: (0, 0), p1: (2, 0), p2: (1, 0)),
        (time: 1, p0: (0, 0.5), p1: (2, 0.5), p2: (1, 0.5)),
    ]),
    (name: "arc", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#;

#[test]
fn a_warning_over_frames_is_printed_once_with_its_range_and_is_an_object_in_json() {
    let dir = tempfile::tempdir().unwrap();
    let text = ron_scene("    timeline: (fps: 4),", COLLINEAR);
    let p = write(dir.path(), "w.ron", &text);
    let o = run(&["check", p.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let lines: Vec<&str> = out.lines().filter(|l| l.contains("warning:")).collect();
    assert_eq!(lines.len(), 1, "{out}");
    assert!(
        lines[0].contains("from t = 0.000 s to 1.000 s (5 frames)"),
        "{out}"
    );

    let o = run(&["check", "--json", p.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["ok"], true);
    assert!(v["histogram_memory"].is_u64(), "bytes as a number");
    let w = &v["warnings"].as_array().unwrap()[..];
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0]["kind"], "collinear_outside_chord");
    assert_eq!(w[0]["curve"], "flat");
    assert_eq!(
        (w[0]["from_time"].as_f64(), w[0]["to_time"].as_f64()),
        (Some(0.0), Some(1.0))
    );
    assert_eq!(w[0]["frames"], 5);

    let out_dir = dir.path().join("o");
    let o = render_ok(&p, &out_dir, "32x16", "2e3", &[]);
    let err = stderr(&o);
    assert_eq!(err.matches("warning:").count(), 1, "{err}");
    assert!(err.contains("5 frames"), "{err}");
}

#[test]
fn a_scene_of_jobs_alone_needs_no_curves() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "jobs.toml",
        "[[jobs]]\nmesh = \"synthetic:molar\"\nmethod = \"lloyd\"\nk = 3\niterations = 1\n",
    );
    let o = run(&["check", p.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("lloyd-geometric-k3-n1 (lloyd on synthetic:molar)"));
    let o = run(&["check", "--json", p.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["jobs"][0]["tag"], "lloyd-geometric-k3-n1");
    assert_eq!(v["curves"], 0);
    let out = dir.path().join("o");
    let o = run(&["render", p.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        out.join("synthetic-molar.lloyd-geometric-k3-n1.seg")
            .is_file()
    );
    assert!(
        entries(&out)
            .iter()
            .all(|f| !f.ends_with(".png") || f.contains("lloyd"))
    );

    // watch runs the jobs too, with no preview to render.
    let watched = dir.path().join("w");
    let mut child = nimbus()
        .args([
            "watch",
            p.to_str().unwrap(),
            "-o",
            watched.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let seg = watched.join("synthetic-molar.lloyd-geometric-k3-n1.seg");
    let start = std::time::Instant::now();
    while !seg.is_file() && start.elapsed() < std::time::Duration::from_secs(60) {
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(seg.is_file(), "watch did not run the job");
    assert!(!watched.join("preview.png").exists());
}

#[test]
fn frames_carry_their_recipe_and_assemble_takes_the_fps_from_the_manifest() {
    let dir = tempfile::tempdir().unwrap();
    let curve = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0)),
        (time: 0.5, p0: (0, 0), p1: (1, 1), p2: (2, 0))]),"#;
    let text = ron_scene("    timeline: (fps: 12),", curve);
    let p = write(dir.path(), "twelve.ron", &text);
    let out = dir.path().join("o");
    render_ok(&p, &out, "16x8", "2e3", &["--seed", "42"]);

    let file = std::fs::File::open(out.join("twelve_00003.png")).unwrap();
    let reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let chunks: std::collections::HashMap<String, String> = reader
        .info()
        .uncompressed_latin1_text
        .iter()
        .map(|c| (c.keyword.clone(), c.text.clone()))
        .collect();
    let sha = nimbus::output::sha256_hex(text.as_bytes());
    assert_eq!(chunks.get("nimbus-scene-sha256"), Some(&sha), "{chunks:?}");
    assert_eq!(chunks.get("nimbus-seed").map(String::as_str), Some("42"));
    assert_eq!(chunks.get("nimbus-frame").map(String::as_str), Some("3"));
    assert_eq!(
        chunks.get("nimbus-version").map(String::as_str),
        Some(env!("CARGO_PKG_VERSION"))
    );

    let gif = dir.path().join("a.gif");
    let o = run(&[
        "assemble",
        out.to_str().unwrap(),
        "-o",
        gif.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("7 frames at 12 fps"), "{}", stderr(&o));
    let total: u32 = gif_delays(&gif).into_iter().map(u32::from).sum();
    // 7 frames at 12 fps: 7/12 s, about 58 hundredths.
    assert!((57..=59).contains(&total), "total delay {total}");

    // Frames without a manifest need --fps.
    std::fs::remove_file(out.join("twelve.manifest.json")).unwrap();
    let o = run(&[
        "assemble",
        out.to_str().unwrap(),
        "-o",
        gif.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--fps"), "{}", stderr(&o));
}

#[test]
fn choice_flags_list_their_values_and_suggest_the_nearest() {
    let o = run(&["segment", "--help"]);
    let help = stdout(&o);
    for listed in [
        "[possible values: bottom-up, top-down, watershed, lloyd]",
        "geometric, geodesic, angular]",
        "normal, plane-fit]",
    ] {
        assert!(help.contains(listed), "{listed}: {help}");
    }
    let o = run(&["render", "--help"]);
    assert!(stdout(&o).contains("[possible values: fast, small]"));
    let o = run(&[
        "segment",
        "synthetic:molar",
        "--method",
        "watershd",
        "-o",
        "x",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("invalid value 'watershd' for '--method <METHOD>'"),
        "{err}"
    );
    assert!(err.contains("did you mean `watershed`?"), "{err}");
    let o = run(&["view", "--help"]);
    assert!(stdout(&o).contains("[possible values: x, y, z, -x, -y, -z]"));
    let o = run(&["view", "m.ply", "-o", "x.png", "--up", "-w"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("invalid value '-w'"), "{}", stderr(&o));
}

#[test]
fn out_of_range_time_and_storyboard_rows_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("scenes/stratus.ron");
    let out = dir.path().join("o");
    let s = scene.to_str().unwrap();
    let o = run(&["render", s, "-o", out.to_str().unwrap(), "--time", "9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--time 9 is past the end of the animation: it lasts 4 s"),
        "{}",
        stderr(&o)
    );
    let o = run(&[
        "render",
        s,
        "-o",
        out.to_str().unwrap(),
        "--storyboard",
        "98",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("the animation has 97 frames"),
        "{}",
        stderr(&o)
    );
    let curve = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#;
    let still = write(dir.path(), "still.ron", &ron_scene("", curve));
    let o = run(&[
        "render",
        still.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--storyboard",
        "4",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("the scene is a still (1 frame)"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists(), "nothing written");
    // The last frame's time itself is in range.
    render_ok(&still, &out, "16x8", "2e3", &["--time", "0"]);
}

#[test]
fn scene_messages_use_the_scene_words_and_point_where_they_should() {
    let dir = tempfile::tempdir().unwrap();
    let curve = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#;
    let text = ron_scene("", curve).replace("seed: 3)", "seed: 3, exposur: 1)");
    let p = write(dir.path(), "f.ron", &text);
    let err = stderr(&run(&["check", p.to_str().unwrap()]));
    assert!(err.contains("unknown field `exposur` in `render`"), "{err}");
    assert!(!err.contains("Raw"), "{err}");

    let toml = "[timeline]\nfps = \"8\"\n";
    let p = write(dir.path(), "n.toml", toml);
    let err = stderr(&run(&["check", p.to_str().unwrap()]));
    assert!(
        err.contains("n.toml:2:7: expected a number, got the string \"8\""),
        "{err}"
    );

    let p = write(dir.path(), "b.toml", "fps = 1\n[timeline\nfps = 8\n");
    let err = stderr(&run(&["check", p.to_str().unwrap()]));
    assert!(err.contains("b.toml:2:1: unclosed table"), "{err}");

    let curves = r#"(name: "wide", keyframes: [(time: 0, p0: (0, 0), p1: (3, 1), p2: (1, 0))]),
        (name: "tall", keyframes: [(time: 0, p0: (0, 0), p1: (1, 3), p2: (0, 1))]),"#;
    let text = ron_scene("", curves);
    let p = write(dir.path(), "div.ron", &text);
    let line = text.lines().position(|l| l.contains("\"wide\"")).unwrap() + 1;
    let col = text
        .lines()
        .nth(line - 1)
        .unwrap()
        .find("\"wide\"")
        .unwrap()
        + 1;
    for cmd in ["check", "render"] {
        let mut args = vec![cmd, p.to_str().unwrap()];
        let out = dir.path().join("o");
        if cmd == "render" {
            args.extend(["-o", out.to_str().unwrap()]);
        }
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2));
        let err = stderr(&o);
        assert!(
            err.starts_with(&format!("error: {}:{line}:{col}: ", p.display())),
            "{err}"
        );
        assert!(
            err.contains("diverges") && err.contains("the curves blamed: 'wide', 'tall'"),
            "{err}"
        );
    }
}

#[test]
fn scene_messages_name_blocks_as_written_and_say_each_thing_once() {
    let dir = tempfile::tempdir().unwrap();
    let space =
        r#"(name: "c", keyframes: [(time: 0, p0: (0, 0, 0), p1: (1, 2, 1), p2: (2, 0, 0))]),"#;
    let flat = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#;
    let cases = [
        (
            ron_scene("    camera: (fogg: 1),", space),
            "unknown field `fogg` in `camera`,",
        ),
        (
            ron_scene("    camera: (keyframes: [(time: 0, fogg: 1)]),", space),
            "unknown field `fogg` in `camera keyframe`,",
        ),
        (
            ron_scene("", flat).replace("seed: 3)", "seed: 3, density_filter: (fogg: 1))"),
            "unknown field `fogg` in `density_filter`,",
        ),
        (
            ron_scene("    jobs: [(fogg: 1)],", flat),
            "unknown field `fogg` in `job`,",
        ),
        (
            ron_scene("", flat).replace("size: (64, 32)", "size: (64.0, 32.0)"),
            "expected a whole number here (such as 64), not a decimal",
        ),
        (
            ron_scene("    timeline: (fps: \"8\"),", flat),
            "expected a number, not a string: drop the quotes",
        ),
        (
            ron_scene("", &flat.replace("(time: 0,", "(time: 0, u: 1e308,")),
            "u must lie strictly between 0 and 1, got 1e308",
        ),
    ];
    for (k, (text, message)) in cases.iter().enumerate() {
        let p = write(dir.path(), &format!("m{k}.ron"), text);
        let o = run(&["check", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2));
        let err = stderr(&o);
        assert!(err.starts_with("error: "), "{err}");
        assert!(err.contains(message), "{message}: {err}");
        assert!(!err.contains("Raw"), "{err}");
        // Once: in the header, not again as the label or the help.
        assert_eq!(err.matches(message).count(), 1, "{err}");
        assert!(err.matches("expected one of").count() <= 1, "{err}");

        // With --json the diagnostic is the result: JSON on stdout and nothing on stderr.
        let o = run(&["check", p.to_str().unwrap(), "--json", "-q"]);
        assert_eq!(o.status.code(), Some(2));
        assert_eq!(stderr(&o), "", "{message}");
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(
            v["diagnostics"][0]["message"]
                .as_str()
                .unwrap()
                .contains(message)
        );
    }
    // A line too long to echo whole says `error:` like the others.
    let p = write(
        dir.path(),
        "deep.ron",
        &format!("Scene(curves: {}", "(".repeat(100_000)),
    );
    let err = stderr(&run(&["check", p.to_str().unwrap()]));
    assert!(err.starts_with("error: "), "{}", &err[..err.len().min(200)]);
}

#[test]
fn a_huge_azimuth_is_a_turn_and_an_infinite_one_is_blamed_on_the_azimuth() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write(
        dir.path(),
        "t.off",
        "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
    );
    let out = dir.path().join("v.png");
    let view = |v: &str| {
        run(&[
            "view",
            mesh.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--views",
            v,
        ])
    };
    assert!(view("1e308:89").status.success());
    let o = view("inf:89");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("azimuth must be a finite number"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("elevation"), "{}", stderr(&o));
}

#[test]
fn the_man_page_holds_every_subcommand_and_its_options() {
    let man = stdout(&run(&["man"]));
    assert!(
        !man.contains("nimbus-render(1)"),
        "a page nothing generates is named"
    );
    let help = stdout(&run(&["--help"]));
    let subcommands: Vec<&str> = help
        .split("Commands:")
        .nth(1)
        .unwrap()
        .lines()
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next())
        .filter(|s| *s != "help")
        .collect();
    assert!(subcommands.len() >= 10, "{subcommands:?}");
    for sub in subcommands {
        let heading = format!(".SS \"nimbus {sub}\"");
        let at = man.find(&heading).unwrap_or_else(|| panic!("no {heading}"));
        let section = &man[at..];
        let section = &section[..section[1..].find(".SS ").map_or(section.len(), |i| i + 1)];
        let sub_help = stdout(&run(&[sub, "--help"]));
        for flag in sub_help
            .split_whitespace()
            .filter(|w| w.starts_with("--") && w.len() > 2)
            .map(|w| {
                w.trim_end_matches([',', '.', ')', ']'])
                    .split(['=', '<'])
                    .next()
                    .unwrap()
            })
        {
            let roff = flag.replace('-', "\\-");
            assert!(
                section.contains(&roff),
                "nimbus {sub}: {flag} is not in the man page"
            );
        }
    }
}

#[test]
fn the_readme_install_lines_work_on_a_fresh_home() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let lines: Vec<&str> = readme
        .lines()
        .map(str::trim)
        .skip_while(|l| !l.starts_with("mkdir -p ~/.local"))
        .take_while(|l| !l.is_empty())
        .map(|l| l.split("  #").next().unwrap().trim())
        .collect();
    assert_eq!(lines.len(), 3, "{lines:?}");
    let home = tempfile::tempdir().unwrap();
    let bin = std::path::Path::new(env!("CARGO_BIN_EXE_nimbus"))
        .parent()
        .unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let o = std::process::Command::new("sh")
        .args(["-ec", &lines.join("\n")])
        .env("HOME", home.path())
        .env("PATH", path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = home.path().join(".local/share/man/man1/nimbus.1");
    assert!(
        std::fs::read_to_string(page)
            .unwrap()
            .contains(".SS \"nimbus segment\"")
    );
    assert!(
        home.path()
            .join(".local/share/bash-completion/completions/nimbus")
            .is_file()
    );
}
