//! The text of an error with its causes, for people: one line, each text once.

/// An error and its causes ([`std::error::Error::source`]) joined by `: `, as the CLI and xtask
/// print them, each text once: a cause already contained in an earlier text is left out, a cause
/// containing the previous text replaces it, and a cause starting with the file the previous
/// text ends with (`reading the recording a.mat` then `a.mat: truncated ...`) does not repeat it
/// (errors that print their source, and contexts that name the file their error names, would
/// otherwise show the same words two to four times).
pub fn error_text(e: &(dyn std::error::Error + 'static)) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut next = Some(e);
    while let Some(cause) = next {
        next = cause.source();
        let mut text = cause.to_string();
        if parts.iter().any(|p| p.contains(&text)) {
            continue;
        }
        match parts.last_mut() {
            Some(last) if text.contains(last.as_str()) => *last = text,
            Some(last) => {
                if let Some((head, rest)) = text.split_once(": ")
                    && !head.is_empty()
                    && let Some(before) = last.strip_suffix(head)
                    && (before.is_empty() || before.ends_with([' ', '/']))
                {
                    text = rest.to_string();
                }
                parts.push(text);
            }
            None => parts.push(text),
        }
    }
    parts.join(": ")
}

#[cfg(test)]
mod tests {
    use super::error_text;
    use std::error::Error;
    use std::fmt;

    /// A message with an optional cause, as a context or an error that prints its source.
    #[derive(Debug)]
    struct E(String, Option<Box<dyn Error + 'static>>);

    impl fmt::Display for E {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str(&self.0)
        }
    }

    impl Error for E {
        fn source(&self) -> Option<&(dyn Error + 'static)> {
            self.1.as_deref()
        }
    }

    fn e(msg: &str, cause: Option<E>) -> E {
        E(msg.to_string(), cause.map(|c| Box::new(c) as Box<dyn Error>))
    }

    #[test]
    fn each_text_of_the_chain_is_shown_once() {
        // an error that prints its source, under a context naming the same file
        let named =
            e("ro/labels.csv: writing ro/labels.csv: read-only", Some(e("writing ro/labels.csv: read-only", None)));
        let top = e("writing ro/labels.csv", Some(named));
        assert_eq!(error_text(&top), "ro/labels.csv: writing ro/labels.csv: read-only");
        let top = e("reading the recording a.txt", Some(e("cannot tell the time unit", None)));
        assert_eq!(error_text(&top), "reading the recording a.txt: cannot tell the time unit");
        let top = e("cannot read dir/a.mat", Some(e("dir/a.mat: truncated: x at byte 8", None)));
        assert_eq!(error_text(&top), "cannot read dir/a.mat: truncated: x at byte 8");
        // only a whole file name at the end is dropped
        let top = e("cannot read dir/ba.mat", Some(e("a.mat: truncated", None)));
        assert_eq!(error_text(&top), "cannot read dir/ba.mat: a.mat: truncated");
        let top = e("cannot read dir/a.mat", Some(e("a.mat: truncated", None)));
        assert_eq!(error_text(&top), "cannot read dir/a.mat: truncated");
        // an io error printed by its owner and again as its source: once
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file or directory (os error 2)");
        let csv = E(format!("out/l.csv: {io}"), Some(Box::new(io)));
        let top = e("method m's output", Some(csv));
        assert_eq!(error_text(&top), "method m's output: out/l.csv: No such file or directory (os error 2)");
    }
}
