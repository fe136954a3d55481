//! The keywords, from one table: their variants, spellings and case-insensitive lookup.

/// Declares [`Kw`] and [`KEYWORDS`] from one table: each keyword's variant and its spelling.
macro_rules! keywords {
    ($($kw:ident = $text:literal,)*) => {
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Kw {
            $($kw,)*
        }

        /// Every keyword with its spelling (upper-case; keywords are case-insensitive).
        pub const KEYWORDS: &[(&str, Kw)] = &[$(($text, Kw::$kw),)*];

        impl Kw {
            pub fn as_str(self) -> &'static str {
                match self {
                    $(Kw::$kw => $text,)*
                }
            }
        }
    };
}

keywords! {
    Program = "PROGRAM",
    Robot = "ROBOT",
    Scene = "SCENE",
    Const = "CONST",
    Var = "VAR",
    Proc = "PROC",
    Func = "FUNC",
    End = "END",
    If = "IF",
    Then = "THEN",
    Elseif = "ELSEIF",
    Else = "ELSE",
    While = "WHILE",
    Do = "DO",
    For = "FOR",
    To = "TO",
    Step = "STEP",
    Loop = "LOOP",
    Break = "BREAK",
    Continue = "CONTINUE",
    Return = "RETURN",
    And = "AND",
    Or = "OR",
    Not = "NOT",
    Mod = "MOD",
    Div = "DIV",
    True = "TRUE",
    False = "FALSE",
    Movj = "MOVJ",
    Movl = "MOVL",
    Movc = "MOVC",
    Speed = "SPEED",
    Accel = "ACCEL",
    Magnet = "MAGNET",
    Wait = "WAIT",
    Print = "PRINT",
    Assert = "ASSERT",
}

/// The longest keyword's length: longer words are never keywords.
const MAX_LEN: usize = 16;

/// For each letter A–Z and each length up to [`MAX_LEN`], the entries of `table` (bits: their
/// indices) whose word starts with that letter and has that length.
const fn index(table: &[(&str, Kw)]) -> [[u64; MAX_LEN + 1]; 26] {
    assert!(table.len() <= 64, "one bit per keyword");
    let mut t = [[0u64; MAX_LEN + 1]; 26];
    let mut i = 0;
    while i < table.len() {
        let word = table[i].0.as_bytes();
        assert!(word.len() <= MAX_LEN, "keywords are short");
        let first = word[0];
        assert!(first.is_ascii_uppercase(), "keywords are spelled in upper case");
        t[(first - b'A') as usize][word.len()] |= 1 << i;
        i += 1;
    }
    t
}

const INDEX: [[u64; MAX_LEN + 1]; 26] = index(KEYWORDS);

/// The entry of `table` that `word` spells in any case: the candidates are the entries of its
/// first letter and its length.
fn find_keyword(table: &[(&str, Kw)], index: &[[u64; MAX_LEN + 1]; 26], word: &str) -> Option<Kw> {
    let first = *word.as_bytes().first()?;
    if !first.is_ascii_alphabetic() || word.len() > MAX_LEN {
        return None;
    }
    let mut bits = index[(first.to_ascii_uppercase() - b'A') as usize][word.len()];
    while bits != 0 {
        let (text, kw) = table[bits.trailing_zeros() as usize];
        if text.eq_ignore_ascii_case(word) {
            return Some(kw);
        }
        bits &= bits - 1;
    }
    None
}

impl Kw {
    /// The keyword a word spells, in any case.
    pub(super) fn lookup(word: &str) -> Option<Kw> {
        find_keyword(KEYWORDS, &INDEX, word)
    }

    /// Keywords that can stand inside an expression; any other keyword starts a statement.
    pub fn in_expression(self) -> bool {
        matches!(self, Kw::And | Kw::Or | Kw::Not | Kw::Mod | Kw::Div | Kw::True | Kw::False)
    }

    /// The keywords that open a block, which an END closes.
    pub fn opens_block(self) -> bool {
        matches!(self, Kw::Proc | Kw::Func | Kw::If | Kw::While | Kw::For | Kw::Loop)
    }

    /// The words inside a block's header line (`IF c THEN`, `FOR i = 1 TO 9 STEP 2 DO`), which
    /// never start a line.
    pub fn in_header(self) -> bool {
        matches!(self, Kw::Then | Kw::Do | Kw::To | Kw::Step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keyword_lookup_by_first_letter_and_length() {
        const TABLE: &[(&str, Kw)] = &[("ENDPROGRAMME", Kw::End), ("E", Kw::Else), ("ENDPROGRAMMES", Kw::Program)];
        let index = index(TABLE);
        assert_eq!(find_keyword(TABLE, &index, "endProgramme"), Some(Kw::End));
        assert_eq!(find_keyword(TABLE, &index, "e"), Some(Kw::Else));
        assert_eq!(find_keyword(TABLE, &index, "ENDPROGRAMMES"), Some(Kw::Program));
        assert_eq!(find_keyword(TABLE, &index, "endprogramm"), None);
        assert_eq!(find_keyword(TABLE, &index, "x"), None);
        assert_eq!(find_keyword(TABLE, &index, &"e".repeat(40)), None);
    }
}
