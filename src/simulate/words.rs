//! State data as 64-bit words: the serialized form of the snapshots (`fmi2SerializeFMUstate`).
//! Numbers go by their bits, so a round trip is exact; every slice carries its length, and a
//! snapshot reads words back into a snapshot of the same run, whose lengths must match.

/// Serialized words that do not fit the run they are read into.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the serialized state does not fit this FMU: {0}")]
pub struct WordsError(pub &'static str);

/// Appends `v` to `out`, its bits.
pub fn put(out: &mut Vec<u64>, v: f64) {
    out.push(v.to_bits());
}

/// Appends the length of `v`, then its values.
pub fn put_slice(out: &mut Vec<u64>, v: &[f64]) {
    out.push(v.len() as u64);
    out.extend(v.iter().map(|x| x.to_bits()));
}

/// Words being read.
#[derive(Debug)]
pub struct Words<'a> {
    words: &'a [u64],
}

impl<'a> Words<'a> {
    /// Reads `words` from the first.
    pub fn new(words: &'a [u64]) -> Self {
        Words { words }
    }

    /// The next word.
    pub fn word(&mut self) -> Result<u64, WordsError> {
        let (&w, rest) = self.words.split_first().ok_or(WordsError("it ends early"))?;
        self.words = rest;
        Ok(w)
    }

    /// The next number.
    pub fn number(&mut self) -> Result<f64, WordsError> {
        self.word().map(f64::from_bits)
    }

    /// The next count (at most the words left, so a damaged length cannot ask for more).
    pub fn count(&mut self) -> Result<usize, WordsError> {
        let n = self.word()?;
        if n > self.words.len() as u64 {
            return Err(WordsError("a length is larger than the data"));
        }
        Ok(n as usize)
    }

    /// The next flag (0 or 1).
    pub fn flag(&mut self) -> Result<bool, WordsError> {
        match self.word()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(WordsError("a flag is neither 0 nor 1")),
        }
    }

    /// A slice written by [`put_slice`] into `out`, whose length it must have.
    pub fn slice(&mut self, out: &mut [f64]) -> Result<(), WordsError> {
        if self.count()? != out.len() {
            return Err(WordsError("a length differs from this FMU's"));
        }
        for o in out {
            *o = self.number()?;
        }
        Ok(())
    }

    /// A slice written by [`put_slice`] into `out`, of any length.
    pub fn vec(&mut self, out: &mut Vec<f64>) -> Result<(), WordsError> {
        let n = self.count()?;
        out.clear();
        for _ in 0..n {
            out.push(self.number()?);
        }
        Ok(())
    }

    /// Whether every word was read.
    pub fn finished(&self) -> bool {
        self.words.is_empty()
    }
}
