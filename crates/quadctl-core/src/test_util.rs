//! Helpers for unit tests in a `no_std` crate.

/// Formats `value` with `Display` into `buf` and returns the text (truncated to `buf`).
pub fn fmt<'a>(buf: &'a mut [u8], value: &dyn core::fmt::Display) -> &'a str {
    struct W<'b> {
        buf: &'b mut [u8],
        len: usize,
    }
    impl core::fmt::Write for W<'_> {
        fn write_str(&mut self, s: &str) -> core::fmt::Result {
            let n = s.len().min(self.buf.len() - self.len);
            self.buf[self.len..self.len + n].copy_from_slice(&s.as_bytes()[..n]);
            self.len += n;
            Ok(())
        }
    }
    let mut w = W { buf, len: 0 };
    let _ = core::fmt::write(&mut w, format_args!("{value}"));
    let len = w.len;
    core::str::from_utf8(&w.buf[..len]).unwrap_or("")
}

/// Declares each named generic test function `fn name<T: Real>()` as two `#[test]`s, one in a
/// module `f32_tests` and one in `f64_tests`, so every law is checked in both precisions.
macro_rules! both {
    ($($name:ident),* $(,)?) => {
        mod f32_tests { $(#[test] fn $name() { super::$name::<f32>() })* }
        mod f64_tests { $(#[test] fn $name() { super::$name::<f64>() })* }
    };
}
pub(crate) use both;
