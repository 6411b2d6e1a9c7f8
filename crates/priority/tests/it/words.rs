//! With the `serde` feature, the enums read the words of the file formats: each variant its
//! `as_str` word, and an unknown word is refused with the list of the known ones.

use priority::{InsertionForm, Profile, TransitionMethod};
use serde::de::DeserializeOwned;

fn read<T: DeserializeOwned>(word: &str) -> Result<T, String> {
    serde_json::from_value(serde_json::Value::String(word.to_owned())).map_err(|e| e.to_string())
}

#[test]
fn every_variant_reads_its_word() {
    for m in [
        TransitionMethod::Jump,
        TransitionMethod::Linear,
        TransitionMethod::Rotate,
    ] {
        assert_eq!(read::<TransitionMethod>(m.as_str()), Ok(m));
    }
    for f in [InsertionForm::Paper, InsertionForm::Inert] {
        assert_eq!(read::<InsertionForm>(f.as_str()), Ok(f));
    }
    for p in [Profile::Linear, Profile::Smoothstep, Profile::Quintic] {
        assert_eq!(read::<Profile>(p.as_str()), Ok(p));
    }
}

#[test]
fn unknown_words_name_the_known_ones() {
    let e = read::<TransitionMethod>("spin").unwrap_err();
    assert!(
        e.contains("unknown variant `spin`, expected one of `jump`, `linear`, `rotate`"),
        "{e}"
    );
    let e = read::<InsertionForm>("none").unwrap_err();
    assert!(e.contains("expected `paper` or `inert`"), "{e}");
    let e = read::<Profile>("cubic").unwrap_err();
    assert!(
        e.contains("expected one of `linear`, `smoothstep`, `quintic`"),
        "{e}"
    );
}
