//! Field path → line and column in the YAML text, for errors found after deserialization.
//!
//! serde_yaml reports positions only for its own errors; checks made on the resolved values
//! (an undefined frame, a negative mass) know the field path instead. This walks the YAML event
//! stream once and records where every path's value starts.

use std::collections::HashMap;
use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
use yaml_rust2::scanner::Marker;

/// Where each field path's value starts, 1-based line and column.
pub(crate) struct Locator {
    positions: HashMap<String, (usize, usize)>,
}

enum Container {
    Map { key: Option<String> },
    Seq { index: usize },
}

struct Recorder {
    stack: Vec<(String, Container)>,
    positions: HashMap<String, (usize, usize)>,
}

impl Recorder {
    /// Path of the value about to start, or None if the next scalar is a mapping key.
    fn value_path(&self) -> Option<String> {
        match self.stack.last() {
            None => Some(String::new()),
            Some((path, Container::Map { key: Some(k) })) => {
                Some(if path.is_empty() { k.clone() } else { format!("{path}.{k}") })
            }
            Some((_, Container::Map { key: None })) => None,
            Some((path, Container::Seq { index })) => Some(format!("{path}[{index}]")),
        }
    }

    /// A value ended: the enclosing container moves on to its next key or element.
    fn value_done(&mut self) {
        match self.stack.last_mut() {
            Some((_, Container::Map { key })) => *key = None,
            Some((_, Container::Seq { index })) => *index += 1,
            None => {}
        }
    }

    fn record(&mut self, path: &str, mark: Marker) {
        // yaml-rust2 lines are 1-based, columns 0-based.
        self.positions.insert(path.to_string(), (mark.line(), mark.col() + 1));
    }
}

impl MarkedEventReceiver for Recorder {
    fn on_event(&mut self, ev: Event, mark: Marker) {
        match ev {
            Event::Scalar(text, ..) => match self.value_path() {
                None => {
                    if let Some((path, Container::Map { key })) = self.stack.last_mut() {
                        let path = path.clone();
                        let full = if path.is_empty() { text.clone() } else { format!("{path}.{text}") };
                        *key = Some(text);
                        self.record(&full, mark);
                        // A block mapping's start event is marked after its first key; the
                        // mapping starts where that key does.
                        let key_at = (mark.line(), mark.col() + 1);
                        if let Some(start) = self.positions.get_mut(&path) {
                            if key_at < *start {
                                *start = key_at;
                            }
                        }
                    }
                }
                Some(p) => {
                    self.record(&p, mark);
                    self.value_done();
                }
            },
            // An alias (`*name`) is a whole value; without this the next key would be taken
            // for this key's value and every later path in the mapping would shift.
            Event::Alias(_) => match self.value_path() {
                Some(p) => {
                    self.record(&p, mark);
                    self.value_done();
                }
                None => {
                    // An alias used as a key: its text is unknown here, so the value that
                    // follows is not recorded.
                    if let Some((_, Container::Map { key })) = self.stack.last_mut() {
                        *key = Some(String::from("\u{0}alias"));
                    }
                }
            },
            Event::MappingStart(..) | Event::SequenceStart(..) => {
                let path = self.value_path().unwrap_or_default();
                self.record(&path, mark);
                let c = if matches!(ev, Event::MappingStart(..)) {
                    Container::Map { key: None }
                } else {
                    Container::Seq { index: 0 }
                };
                self.stack.push((path, c));
            }
            Event::MappingEnd | Event::SequenceEnd => {
                self.stack.pop();
                self.value_done();
            }
            _ => {}
        }
    }
}

impl Locator {
    /// Indexes `text`; a text that does not parse gives an empty index.
    pub(crate) fn new(text: &str) -> Locator {
        let mut rec = Recorder { stack: Vec::new(), positions: HashMap::new() };
        let _ = Parser::new_from_str(text).load(&mut rec, false);
        Locator { positions: rec.positions }
    }

    /// Position of `path`, or of its nearest enclosing field that has one.
    pub(crate) fn find(&self, path: &str) -> Option<(usize, usize)> {
        let mut p = path;
        loop {
            if let Some(&pos) = self.positions.get(p) {
                return Some(pos);
            }
            let cut = p.rfind(['.', '['])?;
            p = &p[..cut];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Locator;

    #[test]
    fn finds_block_and_flow_fields() {
        let text =
            "name: x\nbodies:\n  - name: a\n    mass: 3\n  - { name: b, mass: -1 }\nlist: [1, [2, 3]]\n";
        let l = Locator::new(text);
        assert_eq!(l.find("name"), Some((1, 7)));
        assert_eq!(l.find("bodies[0].mass"), Some((4, 11)));
        assert_eq!(l.find("bodies[1].mass"), Some((5, 22)));
        assert_eq!(l.find("list[1][0]"), Some((6, 12)));
        assert_eq!(l.find("list[1]"), Some((6, 11)));
        // Missing leaf: falls back to the enclosing field.
        assert_eq!(l.find("bodies[1].com[2]"), Some((5, 5)));
        // A block mapping starts at its first key.
        assert_eq!(l.find("bodies[0]"), Some((3, 5)));
    }

    #[test]
    fn an_alias_is_one_value() {
        let text = "a: &m 3\nb: *m\nc: 4\nd: [*m, 5]\n";
        let l = Locator::new(text);
        assert_eq!(l.find("b"), Some((2, 4)));
        assert_eq!(l.find("c"), Some((3, 4)));
        assert_eq!(l.find("d[1]"), Some((4, 9)));
    }
}
