use super::*;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flextraj-io-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_folder_is_replaced_whole_or_not_at_all() {
    let dir = scratch("whole");
    let out = dir.join("plan");
    let first = OutputFolder::begin(&out, FolderKind::Plan, &[]).unwrap();
    first.file("a.txt", b"one").unwrap();
    first.file("b.txt", b"one").unwrap();
    first.commit().unwrap();
    // A second run that fails halfway leaves the first run's files untouched.
    let second = OutputFolder::begin(&out, FolderKind::Plan, &[]).unwrap();
    second.file("a.txt", b"two").unwrap();
    drop(second);
    assert_eq!(std::fs::read(out.join("a.txt")).unwrap(), b"one");
    assert_eq!(std::fs::read(out.join("b.txt")).unwrap(), b"one");
    // A run that completes replaces every file: none of the first run's is left.
    let third = OutputFolder::begin(&out, FolderKind::Plan, &[]).unwrap();
    third.file("a.txt", b"three").unwrap();
    third.commit().unwrap();
    assert_eq!(std::fs::read(out.join("a.txt")).unwrap(), b"three");
    assert!(!out.join("b.txt").exists());
    // No staging or set-aside folder is left beside it.
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, [std::ffi::OsString::from("plan")]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn inputs_other_commands_folders_and_user_files_are_refused() {
    let dir = scratch("refuse");
    let plan = dir.join("plan");
    let f = OutputFolder::begin(&plan, FolderKind::Plan, &[]).unwrap();
    f.file(TRAJECTORY_FILE, b"t\n").unwrap();
    f.commit().unwrap();
    // simulate --plan P --out P
    let e = OutputFolder::begin(&plan, FolderKind::Simulate, &[&plan]).unwrap_err();
    assert!(e.to_string().contains("input"), "{e}");
    // an output folder inside the input, or holding it
    let e = OutputFolder::begin(&plan.join("sim"), FolderKind::Simulate, &[&plan]);
    assert!(e.is_err());
    let e = OutputFolder::begin(&dir, FolderKind::Simulate, &[&plan]);
    assert!(e.is_err());
    // another command's folder
    let e = OutputFolder::begin(&plan, FolderKind::Simulate, &[]).unwrap_err();
    assert!(e.to_string().contains("flextraj plan"), "{e}");
    // a folder with a user's file
    let mine = dir.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "keep me").unwrap();
    let e = OutputFolder::begin(&mine, FolderKind::Plan, &[]).unwrap_err();
    assert!(e.to_string().contains("notes.txt"), "{e}");
    assert_eq!(
        std::fs::read_to_string(mine.join("notes.txt")).unwrap(),
        "keep me"
    );
    // a legacy simulate folder (no manifest) is recognised by its files
    let legacy = dir.join("legacy");
    std::fs::create_dir_all(&legacy).unwrap();
    std::fs::write(legacy.join(SIMULATION_FILE), "t\n").unwrap();
    std::fs::write(legacy.join(SUMMARY_FILE), "{}").unwrap();
    let e = OutputFolder::begin(&legacy, FolderKind::Plan, &[]).unwrap_err();
    assert!(e.to_string().contains("flextraj simulate"), "{e}");
    assert!(OutputFolder::begin(&legacy, FolderKind::Simulate, &[]).is_ok());
    // an output file that is an input file
    let e = refuse_overwriting_input(&plan.join(TRAJECTORY_FILE), &[&plan.join(TRAJECTORY_FILE)]);
    assert!(e.is_err());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn stale_staging_folders_of_killed_runs_are_removed() {
    let dir = scratch("stale");
    let stale = dir.join(".out.partial-999999999");
    std::fs::create_dir_all(&stale).unwrap();
    std::fs::write(stale.join("big.csv"), "x").unwrap();
    let f = OutputFolder::begin(&dir.join("out"), FolderKind::Plan, &[]).unwrap();
    if Path::new("/proc").is_dir() {
        assert!(!stale.exists());
    }
    drop(f);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_interrupted_swap_keeps_the_previous_folder_until_a_new_one_is_complete() {
    let dir = scratch("interrupted");
    let out = dir.join("plan");
    let first = OutputFolder::begin(&out, FolderKind::Plan, &[]).unwrap();
    first.file("a.txt", b"one").unwrap();
    first.commit().unwrap();
    // Killed after the previous folder was set aside, before the new one was renamed in:
    // only the hidden copy and a staging folder are left.
    let old = dir.join(".plan.old-999999999");
    std::fs::rename(&out, &old).unwrap();
    std::fs::create_dir_all(dir.join(".plan.partial-999999999")).unwrap();
    // The next run puts the previous folder back before anything else, and a failure keeps
    // it there.
    let failing = OutputFolder::begin(&out, FolderKind::Plan, &[]).unwrap();
    failing.file("a.txt", b"two").unwrap();
    drop(failing);
    assert_eq!(std::fs::read(out.join("a.txt")).unwrap(), b"one");
    assert!(!old.exists());
    // Killed after the new folder was renamed in, before the old one was removed: the old
    // one stays until a new run completes, then goes.
    std::fs::create_dir_all(&old).unwrap();
    std::fs::write(old.join("a.txt"), b"zero").unwrap();
    let failing = OutputFolder::begin(&out, FolderKind::Plan, &[]).unwrap();
    drop(failing);
    assert!(old.join("a.txt").exists());
    let next = OutputFolder::begin(&out, FolderKind::Plan, &[]).unwrap();
    next.file("a.txt", b"three").unwrap();
    next.commit().unwrap();
    assert_eq!(std::fs::read(out.join("a.txt")).unwrap(), b"three");
    if Path::new("/proc").is_dir() {
        assert!(!old.exists());
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn json_errors_name_file_line_and_column() {
    #[derive(serde::Deserialize, Debug)]
    #[allow(dead_code)]
    struct R {
        x: f64,
    }
    let e = parse_json::<R>(Path::new("s.json"), "{\n \"x\": \"a\"}").unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("s.json, line 2, column"), "{msg}");
    assert!(!msg.contains(" at line "), "{msg}");
}
