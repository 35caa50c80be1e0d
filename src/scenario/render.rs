//! Showing a problem where it is: the field path at a position of RON text, the source line with
//! carets under the value, and the nearest valid name for a misspelt one.

/// Levenshtein distance between two names (ASCII-case-insensitive).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().map(|c| c.to_ascii_lowercase()).collect();
    let b: Vec<char> = b.chars().map(|c| c.to_ascii_lowercase()).collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.iter().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The valid name nearest to `found`, when it is near enough to be a likely misspelling.
pub fn nearest<'a>(found: &str, valid: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (found.chars().count() / 2).max(2);
    valid
        .into_iter()
        .map(|v| (edit_distance(found, v), v))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, v)| v)
}

/// Byte offset of a 1-based (line, column in characters) position, clamped to the text.
pub fn offset_of(text: &str, line: usize, col: usize) -> usize {
    let mut start = 0;
    for _ in 1..line {
        match text[start..].find('\n') {
            Some(i) => start += i + 1,
            None => return text.len(),
        }
    }
    let rest = &text[start..];
    let end = rest.find('\n').unwrap_or(rest.len());
    rest[..end]
        .char_indices()
        .nth(col.saturating_sub(1))
        .map_or(start + end, |(i, _)| start + i)
}

/// The dotted field path (`uavs.r_safe`, `world.targets[1].speed`) being written at byte
/// `offset` of RON text: the keys of the open parentheses and the entry indices of open lists.
pub fn path_at(text: &str, offset: usize) -> String {
    struct Frame {
        list: bool,
        index: usize,
        key: Option<String>,
    }
    let mut frames = vec![Frame {
        list: false,
        index: 0,
        key: None,
    }];
    let bytes = text.as_bytes();
    let end = offset.min(bytes.len());
    let mut i = 0;
    while i < end {
        let b = bytes[i];
        match b {
            b'"' => {
                i += 1;
                while i < end && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < end && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < end && !(bytes[i] == b'*' && bytes[i + 1] == b'/') {
                    i += 1;
                }
                i += 1;
            }
            b'(' | b'[' => frames.push(Frame {
                list: b == b'[',
                index: 0,
                key: None,
            }),
            b')' | b']' if frames.len() > 1 => {
                frames.pop();
            }
            b',' => {
                if let Some(f) = frames.last_mut() {
                    if f.list {
                        f.index += 1;
                    } else {
                        f.key = None;
                    }
                }
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                let start = i;
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                let word = &text[start..i];
                let after = text[i..].trim_start();
                if after.starts_with(':')
                    && !after.starts_with("::")
                    && i <= end
                    && let Some(f) = frames.last_mut().filter(|f| !f.list)
                {
                    f.key = Some(word.to_string());
                }
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    let mut path = String::new();
    // The innermost frame's key is the field at the position only once it is followed by ':'.
    for f in &frames {
        if f.list {
            path.push_str(&format!("[{}]", f.index));
        } else if let Some(k) = &f.key {
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(k);
        }
    }
    path
}

/// Byte offset of the key of the innermost field being written at `offset` (the `name` of
/// `name: value`), when `offset` is inside a struct field.
pub fn key_at(text: &str, offset: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    let end = offset.min(bytes.len());
    // Walk back over the value to the nearest `name:` at the same bracket depth.
    let mut depth = 0i32;
    let mut i = end;
    while i > 0 {
        i -= 1;
        match bytes[i] {
            b')' | b']' => depth += 1,
            b'(' | b'[' => {
                if depth == 0 {
                    return None;
                }
                depth -= 1;
            }
            b',' if depth == 0 => return None,
            b':' if depth == 0 => {
                let mut k = i;
                while k > 0 && bytes[k - 1].is_ascii_whitespace() {
                    k -= 1;
                }
                let stop = k;
                while k > 0 && (bytes[k - 1].is_ascii_alphanumeric() || bytes[k - 1] == b'_') {
                    k -= 1;
                }
                return (k < stop).then_some(k);
            }
            _ => {}
        }
    }
    None
}

/// Byte offset just past the `name: value` that starts at `start` and its trailing comma: the
/// next `,` (included), `)` or `]` outside brackets and strings, across lines.
pub fn field_end(text: &str, start: usize) -> usize {
    let bytes = text.as_bytes();
    let mut depth = 0i32;
    let mut in_str = false;
    let mut i = start.min(bytes.len());
    while i < bytes.len() {
        let b = bytes[i];
        if in_str {
            match b {
                b'\\' => i += 1,
                b'"' => in_str = false,
                _ => {}
            }
        } else {
            match b {
                b'"' => in_str = true,
                b'(' | b'[' => depth += 1,
                b')' | b']' if depth == 0 => return i,
                b')' | b']' => depth -= 1,
                b',' if depth == 0 => return i + 1,
                _ => {}
            }
        }
        i += 1;
    }
    bytes.len()
}

/// `text` with the bytes `from..to` replaced by spaces (newlines kept, so every other position
/// keeps its line and column).
pub fn blank(text: &str, from: usize, to: usize) -> String {
    let mut out = String::with_capacity(text.len());
    for (i, ch) in text.char_indices() {
        if (from..to).contains(&i) && ch != '\n' {
            out.push(' ');
        } else {
            out.push(ch);
        }
    }
    out
}

/// Length in characters of the `name: value` written at byte `offset` (to the next `,`, `)` or
/// `]` outside brackets, or the end of the line), at least 1.
pub fn span_len(text: &str, offset: usize) -> usize {
    let rest = &text[offset.min(text.len())..];
    let mut depth = 0i32;
    let mut n = 0;
    let mut last_non_space = 0;
    let mut in_str = false;
    for ch in rest.chars() {
        if ch == '\n' {
            break;
        }
        if in_str {
            if ch == '"' {
                in_str = false;
            }
        } else {
            match ch {
                '"' => in_str = true,
                '(' | '[' => depth += 1,
                ')' | ']' | ',' if depth == 0 => break,
                ')' | ']' => depth -= 1,
                _ => {}
            }
        }
        n += 1;
        if !ch.is_whitespace() {
            last_non_space = n;
        }
    }
    last_non_space.max(1)
}

/// The source line `line` with `^` under columns `col .. col + len`, indented like rustc's.
pub fn snippet(text: &str, line: usize, col: usize, len: usize) -> String {
    snippet_line(
        text.lines().nth(line.saturating_sub(1)).unwrap_or(""),
        line,
        col,
        len,
    )
}

/// Like [`snippet`], given the source line itself.
pub fn snippet_line(src: &str, line: usize, col: usize, len: usize) -> String {
    let src: String = src
        .chars()
        .map(|c| if c == '\t' { ' ' } else { c })
        .collect();
    let width = line.to_string().len().max(3);
    let pad = " ".repeat(width);
    let avail = src.chars().count().saturating_sub(col.saturating_sub(1));
    let len = len.min(avail).max(1);
    format!(
        "{pad} |\n{line:>width$} | {src}\n{pad} | {}{}",
        " ".repeat(col.saturating_sub(1)),
        "^".repeat(len)
    )
}
