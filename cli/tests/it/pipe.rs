//! Every command piped into a reader that closes early ends quietly, as Unix
//! tools do (`epiflex theory --mu-curve | head -1`): no panic, no backtrace.

use std::io::Read;
use std::os::unix::process::ExitStatusExt;
use std::process::{Command, Stdio};

#[test]
fn every_command_ends_quietly_when_its_reader_goes_away() {
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("s");
    let o = Command::new(env!("CARGO_BIN_EXE_epiflex"))
        .args(["relax", "--n-cells", "8", "--out", state.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success());
    let st = state.join("state.json");
    let out = dir.path().join("out");
    let mode = dir.path().join("mode");
    let cmds: Vec<Vec<&str>> = vec![
        vec!["theory", "--mu-curve", "--points", "200000"],
        vec!["theory", "--mu-curve", "--json", "--points", "20000"],
        vec!["theory"],
        vec!["theory", "--json"],
        vec!["threshold", "--n-cells", "30"],
        vec!["threshold", "--n-cells", "30", "--json"],
        vec!["optimum", "--stroma-modulus", "0.01", "--json"],
        vec!["relax", "--n-cells", "10", "--strain", "0.05"],
        vec!["relax", "--n-cells", "10", "--strain", "0.05", "--json"],
        vec!["energy", "--state", st.to_str().unwrap(), "--json"],
        vec!["mode", "--n-cells", "20", "--out", mode.to_str().unwrap()],
        vec![
            "reproduce",
            "--quick",
            "--only",
            "2a",
            "--out",
            out.to_str().unwrap(),
        ],
        vec!["--help"],
        vec!["relax", "--help"],
    ];
    for args in cmds {
        let mut child = Command::new(env!("CARGO_BIN_EXE_epiflex"))
            .args(&args)
            .env("RUST_BACKTRACE", "1")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut first = [0u8; 1];
        let _ = child.stdout.take().unwrap().read(&mut first); // read one byte, then close
        let status = child.wait().unwrap();
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{args:?}: {err}"
        );
        assert!(
            status.success() || status.signal() == Some(libc_sigpipe()),
            "{args:?}: {status:?} {err}"
        );
    }
}

/// SIGPIPE's number on Linux and the BSDs.
fn libc_sigpipe() -> i32 {
    13
}
