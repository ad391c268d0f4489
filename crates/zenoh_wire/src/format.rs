//! The payload format: JSON (the default) or CBOR, named by the sample's
//! zenoh encoding. The service answers in the format a robot sent.

use zenoh::bytes::Encoding;

/// A payload format, declared in the zenoh encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// application/json (the default).
    Json,
    /// application/cbor.
    Cbor,
}

impl Format {
    /// The format a sample's encoding names: CBOR for `application/cbor`
    /// (with or without a schema suffix), JSON for anything else.
    pub fn of(e: &Encoding) -> Self {
        // The two exact encodings compare without a string; a schema suffix
        // (`application/cbor;operant.Sense`) needs its text.
        if *e == Encoding::APPLICATION_CBOR {
            Format::Cbor
        } else if *e == Encoding::APPLICATION_JSON {
            Format::Json
        } else if std::borrow::Cow::<str>::from(e).starts_with("application/cbor;") {
            Format::Cbor
        } else {
            Format::Json
        }
    }

    /// The zenoh encoding to declare.
    pub fn encoding(self) -> Encoding {
        match self {
            Format::Json => Encoding::APPLICATION_JSON,
            Format::Cbor => Encoding::APPLICATION_CBOR,
        }
    }

    /// Decode a message.
    pub fn decode<T: serde::de::DeserializeOwned>(self, bytes: &[u8]) -> Result<T, String> {
        match self {
            Format::Json => serde_json::from_slice(bytes).map_err(|e| e.to_string()),
            // Through a JSON value: CBOR writers send 0 as an integer, and a
            // float field should take it as JSON's does.
            Format::Cbor => {
                let v: serde_json::Value =
                    ciborium::from_reader(bytes).map_err(|e| e.to_string())?;
                serde_json::from_value(v).map_err(|e| e.to_string())
            }
        }
    }

    /// Encode a message.
    pub fn encode<T: serde::Serialize>(self, value: &T) -> Result<Vec<u8>, String> {
        match self {
            Format::Json => serde_json::to_vec(value).map_err(|e| e.to_string()),
            Format::Cbor => {
                let mut out = Vec::new();
                ciborium::into_writer(value, &mut out).map_err(|e| e.to_string())?;
                Ok(out)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::Cmd;
    use operant_core::MotorCommand;

    #[test]
    fn the_encoding_names_the_format_schema_suffix_or_not() {
        assert_eq!(Format::of(&Encoding::APPLICATION_CBOR), Format::Cbor);
        let suffixed = Encoding::APPLICATION_CBOR.with_schema("operant.Sense");
        assert_eq!(Format::of(&suffixed), Format::Cbor);
        assert_eq!(Format::of(&Encoding::APPLICATION_JSON), Format::Json);
        assert_eq!(Format::of(&Encoding::ZENOH_BYTES), Format::Json);
        for f in [Format::Json, Format::Cbor] {
            assert_eq!(Format::of(&f.encoding()), f);
        }
    }

    #[test]
    fn a_command_keeps_core_s_field_names_at_the_top_level() {
        let c = Cmd::from_core(
            7,
            &MotorCommand {
                omega: 1.5,
                wheel_left: -0.25,
                winner: 3,
                ..MotorCommand::default()
            },
        );
        let v: serde_json::Value = serde_json::to_value(c).unwrap();
        assert_eq!(v["seq"], 7);
        assert_eq!(v["omega"], 1.5);
        assert_eq!(v["wheel_left"], -0.25);
        assert_eq!(v["winner"], 3);
        assert!(v.get("command").is_none() && v.get("training").is_none());
        for f in [Format::Json, Format::Cbor] {
            let back: Cmd = f.decode(&f.encode(&c).unwrap()).unwrap();
            assert_eq!(back, c, "{f:?}");
        }
    }
}
