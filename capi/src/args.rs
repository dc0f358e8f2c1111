//! The caller's pointers and sizes, checked before anything reads or writes through them: a
//! NULL where one is required, a buffer of the wrong length, one that is misaligned or overlaps
//! another, a string without its NUL within its limit. Each error names the argument.

use std::ffi::c_char;

use crate::error::{AscentStatus, Failure, Result};

/// The longest path argument, bytes before its NUL.
pub const ASCENT_MAX_STRING_BYTES: usize = 4096;

/// `p` as a reference, or an error naming `what` when it is NULL or misaligned.
///
/// # Safety
/// A non-NULL `p` points to a valid `T` for `'a`.
pub unsafe fn required<'a, T>(p: *const T, what: &str) -> Result<&'a T> {
    if p.is_null() {
        return Err(Failure::new(
            AscentStatus::NullPointer,
            format!("`{what}` is NULL"),
        ));
    }
    aligned(p, what)?;
    // SAFETY: non-NULL and aligned; valid by the caller's contract.
    Ok(unsafe { &*p })
}

/// `p` as a mutable reference, or an error naming `what` when it is NULL or misaligned.
///
/// # Safety
/// A non-NULL `p` points to writable storage for a `T` for `'a`, used by nothing else meanwhile.
pub unsafe fn output<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T> {
    if p.is_null() {
        return Err(Failure::new(
            AscentStatus::NullPointer,
            format!("`{what}` is NULL"),
        ));
    }
    aligned(p, what)?;
    // SAFETY: non-NULL and aligned; valid by the caller's contract.
    Ok(unsafe { &mut *p })
}

fn aligned<T>(p: *const T, what: &str) -> Result<()> {
    if !p.is_aligned() {
        return Err(Failure::argument(format!(
            "`{what}` ({p:p}) is not aligned to {} bytes",
            std::mem::align_of::<T>()
        )));
    }
    Ok(())
}

/// The caller's buffer `p` (the argument `what`) of `len` elements (the argument `len_name`),
/// which must be `want` (`rule` says why, for the message). A buffer of length 0 may be NULL.
///
/// # Safety
/// A non-NULL `p` points to `len` valid `T`s for `'a`.
pub unsafe fn buffer<'a, T>(
    p: *const T,
    len: usize,
    want: usize,
    (what, len_name): (&str, &str),
    rule: impl FnOnce() -> String,
) -> Result<&'a [T]> {
    if len != want {
        return Err(Failure::size(format!(
            "`{len_name}` is {len}; {} needs {want}",
            rule()
        )));
    }
    if len == 0 {
        return Ok(&[]);
    }
    let p = unsafe { required(p, what)? };
    // SAFETY: non-NULL, aligned, `len` elements by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

/// [`buffer`], for writing.
///
/// # Safety
/// A non-NULL `p` points to `len` writable `T`s for `'a`, used by nothing else meanwhile.
pub unsafe fn buffer_mut<'a, T>(
    p: *mut T,
    len: usize,
    want: usize,
    (what, len_name): (&str, &str),
    rule: impl FnOnce() -> String,
) -> Result<&'a mut [T]> {
    if len != want {
        return Err(Failure::size(format!(
            "`{len_name}` is {len}; {} needs {want}",
            rule()
        )));
    }
    if len == 0 {
        return Ok(&mut []);
    }
    let p = unsafe { output(p, what)? };
    // SAFETY: non-NULL, aligned, `len` elements by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, len) })
}

/// An error when two of the caller's buffers share a byte (an output written over an input, or
/// over another output, would be read half-written).
pub fn disjoint(buffers: &[(&str, *const u8, usize)]) -> Result<()> {
    for (i, &(a, pa, la)) in buffers.iter().enumerate() {
        for &(b, pb, lb) in &buffers[i + 1..] {
            let (sa, sb) = (pa as usize, pb as usize);
            if la > 0 && lb > 0 && sa < sb.saturating_add(lb) && sb < sa.saturating_add(la) {
                return Err(Failure::argument(format!("`{a}` and `{b}` overlap")));
            }
        }
    }
    Ok(())
}

/// A slice named `what`, as [`disjoint`] takes it.
pub fn span<'n, T>(what: &'n str, s: &[T]) -> (&'n str, *const u8, usize) {
    (what, s.as_ptr().cast(), std::mem::size_of_val(s))
}

/// A NUL-terminated UTF-8 string argument of at most `max` bytes; its end is looked for no
/// further than that.
///
/// # Safety
/// A non-NULL `p` points to readable bytes up to its NUL or `max + 1` bytes, whichever is first.
pub unsafe fn string<'a>(p: *const c_char, what: &str, max: usize) -> Result<&'a str> {
    let p = unsafe { required(p.cast::<u8>(), what)? } as *const u8;
    let mut n = 0;
    // SAFETY: readable up to the NUL or max + 1 bytes by the caller's contract.
    while n <= max && unsafe { *p.add(n) } != 0 {
        n += 1;
    }
    if n > max {
        return Err(Failure::argument(format!(
            "`{what}` has no NUL within {max} bytes: at most {max} bytes, NUL-terminated"
        )));
    }
    // SAFETY: n readable bytes before the NUL.
    let bytes = unsafe { std::slice::from_raw_parts(p, n) };
    std::str::from_utf8(bytes).map_err(|e| Failure::argument(format!("`{what}` is not UTF-8: {e}")))
}

/// Copies `text` into the caller's `buf` of `len` bytes, NUL-terminated, and its length (bytes,
/// without the NUL) into `needed` when that is not NULL. A `buf` too small gets what fits (cut
/// at a character's boundary) and the call fails with [`AscentStatus::Size`]; `buf` may be NULL
/// when `len` is 0 (to learn `needed`).
///
/// # Safety
/// A non-NULL `buf` points to `len` writable bytes; a non-NULL `needed` to a writable `size_t`.
pub unsafe fn write_text(
    text: &str,
    buf: *mut c_char,
    len: usize,
    needed: *mut usize,
    what: &str,
) -> Result<()> {
    if !needed.is_null() {
        // SAFETY: checked non-NULL; the caller's contract.
        unsafe { *output(needed, "needed")? = text.len() };
    }
    if len == 0 {
        return Err(Failure::size(format!(
            "`len` is 0; the text needs {} bytes and its NUL",
            text.len()
        )));
    }
    let out = unsafe { buffer_mut(buf.cast::<u8>(), len, len, (what, "len"), String::new)? };
    let mut n = text.len().min(len - 1);
    while !text.is_char_boundary(n) {
        n -= 1;
    }
    out[..n].copy_from_slice(&text.as_bytes()[..n]);
    out[n] = 0;
    if n < text.len() {
        return Err(Failure::size(format!(
            "`len` is {len}; the text needs {} bytes and its NUL (cut short into `{what}`)",
            text.len()
        )));
    }
    Ok(())
}

/// Writes a fixed-size C string field: `text` cut to fit (at a character's boundary),
/// NUL-terminated.
pub fn fill<const N: usize>(field: &mut [c_char; N], text: &str) {
    *field = [0; N];
    let mut n = text.len().min(N - 1);
    while !text.is_char_boundary(n) {
        n -= 1;
    }
    for (f, &b) in field.iter_mut().zip(&text.as_bytes()[..n]) {
        *f = b as c_char;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_string_without_its_nul_within_the_limit_is_refused_unread_beyond() {
        let bytes = *b"abcdef";
        let r = unsafe { string(bytes.as_ptr().cast(), "name", 5) };
        assert!(r.unwrap_err().msg.contains("no NUL within 5 bytes"));
        let ok = *b"abc\0";
        assert_eq!(
            unsafe { string(ok.as_ptr().cast(), "name", 3) }.unwrap(),
            "abc"
        );
    }

    #[test]
    fn overlapping_buffers_are_named() {
        let v = [0u8; 16];
        let p = v.as_ptr();
        let e = disjoint(&[("in", p, 8), ("out", unsafe { p.add(7) }, 8)]).unwrap_err();
        assert_eq!(e.msg, "`in` and `out` overlap");
        disjoint(&[("in", p, 8), ("out", unsafe { p.add(8) }, 8)]).unwrap();
    }

    #[test]
    fn text_is_cut_at_a_character_boundary_and_the_needed_length_given() {
        let mut buf = [1 as c_char; 4];
        let mut needed = 0usize;
        let e = unsafe { write_text("aéb", buf.as_mut_ptr(), 3, &mut needed, "buf") }.unwrap_err();
        assert_eq!(e.status, AscentStatus::Size);
        assert_eq!(needed, 4);
        assert_eq!(buf[..2], [b'a' as c_char, 0]);
        let mut big = [1 as c_char; 5];
        unsafe { write_text("aéb", big.as_mut_ptr(), 5, &mut needed, "buf") }.unwrap();
        assert_eq!(big[4], 0);
    }
}
