//! Bytes as a `data:` URI (RFC 2397) in standard base64 with padding (RFC 4648, section 4),
//! for the camera captures a recording keeps: a browser shows one with no file and no
//! network. Encoding only; nothing here reads one back.

/// The base64 alphabet of RFC 4648, section 4.
const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// `data:MEDIA_TYPE;base64,...` of `bytes`.
pub fn data_uri(media_type: &str, bytes: &[u8]) -> String {
    let prefix = format!("data:{media_type};base64,");
    let mut out = String::with_capacity(prefix.len() + bytes.len().div_ceil(3) * 4);
    out.push_str(&prefix);
    push_base64(&mut out, bytes);
    out
}

/// Appends `bytes` in base64 to `out`: each 3 bytes as 4 characters of 6 bits each, the last
/// group padded with `=`.
fn push_base64(out: &mut String, bytes: &[u8]) {
    for group in bytes.chunks(3) {
        let b = [
            group[0],
            group.get(1).copied().unwrap_or(0),
            group.get(2).copied().unwrap_or(0),
        ];
        let bits = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        let sextet = |i: u32| char::from(ALPHABET[((bits >> (18 - 6 * i)) & 0x3f) as usize]);
        // A group of n bytes fills n + 1 characters; the rest are padding.
        for i in 0..4 {
            out.push(if i as usize <= group.len() {
                sextet(i)
            } else {
                '='
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_test_vectors_of_rfc_4648() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(
                data_uri("text/plain", input.as_bytes()),
                format!("data:text/plain;base64,{expected}"),
                "{input:?}"
            );
        }
    }

    #[test]
    fn every_byte_value_uses_the_whole_alphabet() {
        let bytes: Vec<u8> = (0..=255).collect();
        let uri = data_uri("application/octet-stream", &bytes);
        let body = uri
            .strip_prefix("data:application/octet-stream;base64,")
            .expect("the prefix");
        assert_eq!(body.len(), 344, "256 bytes: 86 groups of 4");
        assert!(body.starts_with("AAECAwQFBgcICQoLDA0ODxAR"));
        assert!(body.ends_with("+/w=="), "{body}");
        for c in ALPHABET {
            assert!(body.as_bytes().contains(c), "{}", char::from(*c));
        }
    }
}
