//! A line that repeats (a faulted sensor read every idle poll) is shown and logged once; when it
//! changes or stops, one line says how often it came.

/// Collapses runs of the same line.
#[derive(Debug, Default)]
pub struct Repeats {
    last: Option<String>,
    /// Times `last` came again after it was first passed on.
    again: u64,
}

impl Repeats {
    /// The lines to pass on for `line`: itself when new (after the count of the run it ends),
    /// nothing when it repeats the last one.
    pub fn line(&mut self, line: &str) -> Vec<String> {
        if self.last.as_deref() == Some(line) {
            self.again += 1;
            return Vec::new();
        }
        let mut out: Vec<String> = self.end().into_iter().collect();
        out.push(line.to_string());
        self.last = Some(line.to_string());
        out
    }

    /// The run is over (the fault cleared): how often its line came again, if it did.
    pub fn end(&mut self) -> Option<String> {
        let last = self.last.take()?;
        let again = std::mem::take(&mut self.again);
        (again > 0).then(|| format!("{last} (repeated {again} more times)"))
    }
}

#[cfg(test)]
mod tests {
    use super::Repeats;

    #[test]
    fn a_repeating_line_is_passed_on_once_then_counted() {
        let mut r = Repeats::default();
        assert_eq!(r.line("sensor: down"), vec!["sensor: down"]);
        for _ in 0..985 {
            assert!(r.line("sensor: down").is_empty());
        }
        assert_eq!(
            r.line("sensor: other"),
            vec!["sensor: down (repeated 985 more times)", "sensor: other"]
        );
        assert_eq!(r.end(), None, "\"other\" came once");
        assert_eq!(r.line("sensor: down"), vec!["sensor: down"]);
    }
}
