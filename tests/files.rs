#![cfg(unix)]
//! Files the CLI writes appear whole or not at all, and writing does not damage what the path
//! named: a symlink stays a link (its target gets the bytes), a device stays a device, a replaced
//! file keeps its permissions, a failure leaves no temporary file.

use std::os::unix::fs::{FileTypeExt, PermissionsExt};

use ascent::files::write_atomically;

mod common;

fn dir(name: &str) -> common::Scratch {
    common::Scratch::new(&format!("files-{name}"))
}

#[test]
fn a_replaced_file_keeps_its_permissions() {
    let d = dir("mode");
    let f = d.join("out.json");
    std::fs::write(&f, "old").unwrap();
    std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o640)).unwrap();
    write_atomically(&f, b"new").unwrap();
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
    assert_eq!(
        std::fs::metadata(&f).unwrap().permissions().mode() & 0o777,
        0o640
    );
}

#[test]
fn a_symlink_is_written_through_and_stays_a_link() {
    let d = dir("link");
    let target = d.join("real.json");
    std::fs::write(&target, "old").unwrap();
    let link = d.join("link.json");
    std::os::unix::fs::symlink("real.json", &link).unwrap();
    write_atomically(&link, b"new").unwrap();
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
    // A dangling link creates its target.
    let dangling = d.join("dangling.json");
    std::os::unix::fs::symlink("made.json", &dangling).unwrap();
    write_atomically(&dangling, b"made").unwrap();
    assert_eq!(
        std::fs::read_to_string(d.join("made.json")).unwrap(),
        "made"
    );
    assert!(std::fs::symlink_metadata(&dangling)
        .unwrap()
        .file_type()
        .is_symlink());
}

#[test]
fn a_device_is_written_in_place_not_replaced() {
    write_atomically(std::path::Path::new("/dev/null"), b"nothing").unwrap();
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
}

#[test]
fn a_failed_write_leaves_nothing_behind() {
    let d = dir("fail");
    let err = write_atomically(&d.join("missing/sub/out.json"), b"x").unwrap_err();
    assert!(err.to_string().contains("missing/sub/out.json"), "{err}");
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        0,
        "no temporary file is left"
    );
}
