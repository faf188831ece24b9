//! Numbers and words as the page shows them to people: a number to a few
//! significant digits, trailing zeros dropped (plain between 0.001 and
//! 100,000, else with an exponent: `225.6`, `0.08222`, `1.456e-7`,
//! `3.307e7`), an integer with
//! thousands separators (`131,400`; four digits stay together), a missing value as a dash, a boolean
//! as yes or no. [`text`] brings the free text the report's JSON carries
//! (outcome sentences written by the harness) to the same form, and
//! [`unreadable`] finds what the page must never show: `Some(`, `None`,
//! `true`, `false`, a float of seven or more significant digits.

/// What the page shows for a missing value.
pub const MISSING: &str = "\u{2014}";

/// `x` to `sig` significant digits, trailing zeros of the fraction
/// dropped: an integral value (below 1e9) as an integer with thousands
/// separators, a magnitude in [0.001, 100,000) in plain notation, others
/// with an exponent; NaN as [`MISSING`].
pub fn num(x: f64, sig: usize) -> String {
    let sig = sig.max(1);
    if x.is_nan() {
        return MISSING.into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "\u{221e}" } else { "-\u{221e}" }.into();
    }
    if x == 0.0 {
        return "0".into();
    }
    if x.fract() == 0.0 && x.abs() < 1e9 {
        return int(x as i64);
    }
    let mag = x.abs().log10().floor();
    if (-3.0..5.0).contains(&mag) {
        let dec = (sig as f64 - 1.0 - mag).max(0.0) as usize;
        let s = format!("{x:.dec$}");
        // Rounding up may reach the next power of ten; the digits stay right.
        return match s.split_once('.') {
            Some((whole, frac)) => {
                let frac = frac.trim_end_matches('0');
                if frac.is_empty() { separate(whole) } else { format!("{}.{frac}", separate(whole)) }
            }
            None => separate(&s),
        };
    }
    let dec = sig - 1;
    let s = format!("{x:.dec$e}");
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
        _ => s,
    }
}

/// An integer, with thousands separators from five digits on: `131,400`,
/// `-27,500`, `8411`.
pub fn int(n: i64) -> String {
    separate(&n.to_string())
}

/// Commas between the thousands of a string of five or more digits (with
/// its sign); four digits stay together, as in `step 2000`.
fn separate(digits: &str) -> String {
    let (sign, d) = digits.strip_prefix('-').map_or(("", digits), |d| ("-", d));
    if d.len() < 5 {
        return digits.to_string();
    }
    let mut out = String::with_capacity(d.len() + d.len() / 3);
    for (i, c) in d.chars().enumerate() {
        if i > 0 && (d.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    format!("{sign}{out}")
}

/// A boolean as a word.
pub fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

/// An optional number, or [`MISSING`].
pub fn opt(x: Option<f64>, sig: usize) -> String {
    x.map_or(MISSING.into(), |x| num(x, sig))
}

/// Where `s` at byte `i` starts a word (not inside one).
fn starts_word(s: &str, i: usize) -> bool {
    s[..i].chars().next_back().is_none_or(|c| !(c.is_alphanumeric() || c == '_'))
}

fn ends_word(s: &str, i: usize) -> bool {
    s[i..].chars().next().is_none_or(|c| !(c.is_alphanumeric() || c == '_'))
}

/// The number starting at byte `i` of `s` (digits, an optional fraction,
/// an optional exponent), as its length and whether it has a fraction or
/// an exponent; `None` unless `i` starts a number (a digit after no letter,
/// digit or point).
fn number_at(s: &str, i: usize) -> Option<(usize, bool)> {
    let b = s.as_bytes();
    if !b[i].is_ascii_digit() || i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'.' || b[i - 1] == b'_') {
        return None;
    }
    let digits = |mut j: usize| {
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        j
    };
    let mut j = digits(i);
    let mut float = false;
    if j + 1 < b.len() && b[j] == b'.' && b[j + 1].is_ascii_digit() {
        j = digits(j + 1);
        float = true;
    }
    if j < b.len() && (b[j] == b'e' || b[j] == b'E') {
        let k = if j + 1 < b.len() && (b[j + 1] == b'-' || b[j + 1] == b'+') { j + 2 } else { j + 1 };
        if k < b.len() && b[k].is_ascii_digit() {
            j = digits(k);
            float = true;
        }
    }
    Some((j - i, float))
}

/// Significant digits of a number as written: those of its mantissa from
/// the first non-zero one.
pub fn significant_digits(number: &str) -> usize {
    let mantissa = number.split(['e', 'E']).next().unwrap_or("");
    mantissa.chars().filter(char::is_ascii_digit).skip_while(|&c| c == '0').count()
}

/// Free text for people: `Some(x)` as `x`, `None` (or a lone `-`, the
/// JSON's "nothing to show") as a dash, `true` and `false` as yes and no,
/// a float of more than six significant digits to four.
pub fn text(s: &str) -> String {
    if s.trim() == "-" {
        return MISSING.into();
    }
    let mut out = String::with_capacity(s.len());
    // Closing brackets of the `Some(` left out, by depth.
    let mut open: Vec<bool> = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let rest = &s[i..];
        let word = starts_word(s, i);
        if word && rest.starts_with("Some(") {
            open.push(true);
            i += 5;
            continue;
        }
        let c = rest.chars().next().expect("not at the end");
        if c == '(' {
            open.push(false);
        } else if c == ')' && open.pop() == Some(true) {
            i += 1;
            continue;
        }
        if word {
            let mut replaced = false;
            for (w, to) in [("None", MISSING), ("true", "yes"), ("false", "no")] {
                if rest.starts_with(w) && ends_word(s, i + w.len()) {
                    out += to;
                    i += w.len();
                    replaced = true;
                    break;
                }
            }
            if replaced {
                continue;
            }
        }
        if let Some((len, float)) = number_at(s, i) {
            let token = &s[i..i + len];
            match token.parse::<f64>() {
                Ok(x) if float && significant_digits(token) > 6 => out += &num(x, 4),
                _ => out += token,
            }
            i += len;
            continue;
        }
        out.push(c);
        i += c.len_utf8();
    }
    out
}

/// What `text` shows that a person should not have to read: each `Some(`,
/// `None`, `true`, `false` and float of seven or more significant digits,
/// with a little of its context.
pub fn unreadable(text: &str) -> Vec<String> {
    let mut found = Vec::new();
    let context = |i: usize, len: usize| {
        let (mut a, mut b) = (i.saturating_sub(40), (i + len + 20).min(text.len()));
        while !text.is_char_boundary(a) {
            a -= 1;
        }
        while !text.is_char_boundary(b) {
            b += 1;
        }
        text[a..b].replace('\n', " ")
    };
    let mut i = 0;
    while i < text.len() {
        let rest = &text[i..];
        if rest.starts_with("Some(") {
            found.push(format!("`Some(` in \"{}\"", context(i, 5)));
        }
        if starts_word(text, i) {
            for w in ["None", "true", "false"] {
                if rest.starts_with(w) && ends_word(text, i + w.len()) {
                    found.push(format!("`{w}` in \"{}\"", context(i, w.len())));
                }
            }
        }
        if let Some((len, float)) = number_at(text, i) {
            let token = &text[i..i + len];
            if float && significant_digits(token) > 6 {
                found.push(format!("`{token}` in \"{}\"", context(i, len)));
            }
            i += len;
            continue;
        }
        i += rest.chars().next().map_or(1, char::len_utf8);
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_people_write_them() {
        assert_eq!(num(2.255973186038317e2, 4), "225.6");
        assert_eq!(num(0.0822225969827344, 4), "0.08222");
        assert_eq!(num(1.455771880372325e-7, 4), "1.456e-7");
        assert_eq!(num(33074071.18033861, 4), "3.307e7");
        assert_eq!(num(131400.0, 4), "131,400");
        assert_eq!(num(-27500.0, 4), "-27,500");
        assert_eq!(num(8411.0, 4), "8411");
        assert_eq!(num(12345.67, 4), "12,346");
        assert_eq!(num(0.001, 1), "0.001");
        assert_eq!(num(0.9, 3), "0.9");
        assert_eq!(num(0.0625, 4), "0.0625");
        assert_eq!(num(1e-3, 4), "0.001");
        assert_eq!(num(2e-7, 4), "2e-7");
        assert_eq!(num(8.2e-7, 4), "8.2e-7");
        assert_eq!(num(99.96, 3), "100");
        assert_eq!(num(0.0, 4), "0");
        assert_eq!(num(f64::NAN, 4), MISSING);
        assert_eq!(int(812), "812");
        assert_eq!(int(1_413_500), "1,413,500");
        assert_eq!(opt(None, 3), MISSING);
        assert_eq!(yes_no(true), "yes");
        for x in [225.597, 0.0822, 1.4557e-7, 3.3e7, 12345.67, 99.96] {
            let shown = num(x, 4).replace(',', "");
            let back: f64 = shown.parse().unwrap_or_else(|_| panic!("{shown} is not a number"));
            assert!((back - x).abs() <= 5e-4 * x.abs(), "{x} shown as {shown}");
        }
    }

    #[test]
    fn text_loses_debug_forms_and_long_floats() {
        let s = "no convergence to 1e-4 in 100000 steps (ratio 2.255973186038317e2); finite: true; \
                 before the first break (step Some(244)) until break number None differs; same: false \
                 (nested Some((1, 2))); versions 12.0.2, beta 1e3, Nonexistent, untrue";
        let t = text(s);
        assert_eq!(
            t,
            "no convergence to 1e-4 in 100000 steps (ratio 225.6); finite: yes; before the first break (step 244) \
             until break number \u{2014} differs; same: no (nested (1, 2)); versions 12.0.2, beta 1e3, \
             Nonexistent, untrue"
        );
        assert!(unreadable(&t).is_empty(), "{:?}", unreadable(&t));
        let bad = unreadable(s);
        assert_eq!(bad.len(), 6, "{bad:?}");
        assert!(bad[0].starts_with("`2.255973186038317e2`"), "{bad:?}");
    }

    #[test]
    fn significant_digits_of_written_numbers() {
        assert_eq!(significant_digits("0.000759358"), 6);
        assert_eq!(significant_digits("0.0007593589"), 7);
        assert_eq!(significant_digits("1.000e-3"), 4);
        assert_eq!(significant_digits("2.255973186038317e2"), 16);
    }
}
