//! Fixtures of the command-line tests: scratch folders and the binary.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// A fresh scratch folder for one test (`flextraj-{prefix}-{name}-{pid}` in the temporary
/// folder), removed when dropped.
pub struct Scratch(pub PathBuf);

impl Scratch {
    pub fn new(prefix: &str, name: &str) -> Scratch {
        let dir =
            std::env::temp_dir().join(format!("flextraj-{prefix}-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch folder");
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs the `flextraj` binary with `args`.
pub fn flextraj(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flextraj"))
        .args(args)
        .output()
        .expect("the flextraj binary runs")
}
