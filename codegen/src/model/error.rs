//! Errors in a model file: where (file, line, column, field path) and what was expected.

use std::fmt;

/// One problem found in a model file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelError {
    /// The file, as given by the caller.
    pub file: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// Field path such as `structures[1].revolute.cylinder` (empty for the whole file).
    pub path: String,
    /// What is wrong.
    pub message: String,
    /// What was expected instead, when that helps.
    pub expected: Option<String>,
}

impl ModelError {
    /// An error at a field; the location is filled in later from the path.
    pub fn at(path: impl Into<String>, message: impl Into<String>) -> Self {
        ModelError {
            file: String::new(),
            line: None,
            column: None,
            path: path.into(),
            message: message.into(),
            expected: None,
        }
    }

    /// Adds what was expected.
    pub fn expected(mut self, what: impl Into<String>) -> Self {
        self.expected = Some(what.into());
        self
    }

    /// The file could not be read.
    pub fn io(file: String, message: String) -> Self {
        ModelError {
            file,
            line: None,
            column: None,
            path: String::new(),
            message: format!("cannot read the model file: {message}"),
            expected: None,
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "error: {}", self.message)?;
        write!(f, "  --> {}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.column {
                write!(f, ":{col}")?;
            }
        }
        if !self.path.is_empty() {
            write!(f, "\n   = field: {}", self.path)?;
        }
        if let Some(e) = &self.expected {
            write!(f, "\n   = expected: {e}")?;
        }
        Ok(())
    }
}

/// Every problem found in one read of a model file (at least one).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelErrors(pub Vec<ModelError>);

impl ModelErrors {
    /// A list of one.
    pub fn single(e: ModelError) -> Self {
        ModelErrors(vec![e])
    }
}

impl fmt::Display for ModelErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        if self.0.len() > 1 {
            write!(f, "\nerror: the model has {} errors", self.0.len())?;
        }
        Ok(())
    }
}

impl std::error::Error for ModelErrors {}
