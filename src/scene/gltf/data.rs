//! The bytes behind a glTF: buffers (the GLB's BIN chunk, data URIs,
//! external files resolved relative to the `.gltf`), images, and the range
//! checks that keep a truncated or lying file an error rather than a panic.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::{buffer, Accessor, Document};

use crate::base::error::{Error, Location, Result};
use crate::scene::texture::TextureSource;

/// Every buffer's bytes, index by index, each checked to hold at least its
/// declared `byteLength`, and every buffer view checked to lie inside its
/// buffer.
pub(super) fn load_buffers(
    doc: &Document,
    blob: Option<Vec<u8>>,
    path: &Path,
) -> Result<Vec<Vec<u8>>> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let at = Location::file(path);
    let mut blob = blob;
    let mut out = Vec::new();
    for b in doc.buffers() {
        let i = b.index();
        let (bytes, what) = match b.source() {
            buffer::Source::Bin => match blob.take() {
                Some(bytes) => (bytes, "the GLB's BIN chunk".to_string()),
                None => {
                    return Err(Error::invalid(
                        at,
                        format!("buffer {i} has no uri and the file has no GLB BIN chunk"),
                    ))
                }
            },
            buffer::Source::Uri(uri) => {
                let (bytes, what) = read_uri(uri, dir, path)
                    .map_err(|m| Error::invalid(at.clone(), format!("buffer {i}: {m}")))?;
                (bytes, what)
            }
        };
        if bytes.len() < b.length() {
            return Err(Error::invalid(
                at,
                format!(
                    "buffer {i} ({what}) holds {} bytes but its byteLength is {} (truncated?)",
                    bytes.len(),
                    b.length()
                ),
            ));
        }
        out.push(bytes);
    }
    for v in doc.views() {
        let b = v.buffer().index();
        let end = v.offset() as u128 + v.length() as u128;
        if end > out[b].len() as u128 {
            return Err(Error::invalid(
                at,
                format!(
                    "buffer view {} ends at byte {end}, past the end of buffer {b} ({} bytes)",
                    v.index(),
                    out[b].len()
                ),
            ));
        }
    }
    Ok(out)
}

/// The bytes of a data URI or of an external file; `Err` is a sentence
/// naming the file.
fn read_uri(uri: &str, dir: &Path, gltf: &Path) -> Result<(Vec<u8>, String), String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        return decode_data_uri(rest).map(|b| (b, "a data URI".into()));
    }
    let file = external_path(uri, dir)?;
    if file == gltf {
        return Err(format!("`{uri}` is the glTF file itself"));
    }
    let bytes = std::fs::read(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    Ok((bytes, file.display().to_string()))
}

/// An external URI as a path beside the `.gltf` (percent-escapes decoded;
/// other schemes refused).
pub(super) fn external_path(uri: &str, dir: &Path) -> Result<PathBuf, String> {
    if uri.contains("://") {
        return Err(format!("`{uri}` is not a relative file path (only files beside the .gltf and data URIs are read)"));
    }
    let decoded = percent_decode(uri).ok_or_else(|| format!("`{uri}` has a bad %-escape"))?;
    Ok(dir.join(decoded))
}

fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The payload of `data:[<mime>][;base64],<data>` (after `data:`).
fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    let (head, data) = rest
        .split_once(',')
        .ok_or("a data URI without a `,` before its data")?;
    if head.ends_with(";base64") {
        base64(data).ok_or_else(|| "a data URI whose base64 data is malformed".to_string())
    } else {
        percent_decode(data)
            .map(String::into_bytes)
            .ok_or_else(|| "a data URI with a bad %-escape".to_string())
    }
}

/// Standard base64 (RFC 4648, `+` and `/`, `=` padding optional).
pub(super) fn base64(text: &str) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        } as u32)
    };
    let digits: Vec<u8> = text.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    let digits = match digits.iter().position(|&c| c == b'=') {
        Some(p) if digits[p..].iter().all(|&c| c == b'=') && digits[p..].len() <= 2 => &digits[..p],
        Some(_) => return None,
        None => &digits[..],
    };
    if digits.len() % 4 == 1 {
        return None;
    }
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            acc |= value(c)? << (18 - 6 * k);
        }
        let n = chunk.len() - 1;
        out.extend_from_slice(&acc.to_be_bytes()[1..1 + n]);
    }
    Some(out)
}

/// Where a glTF image's encoded bytes are: a file beside the `.gltf`, or
/// bytes held in a buffer view or a data URI.
pub(super) fn image_source(
    image: &::gltf::Image,
    buffers: &[Vec<u8>],
    path: &Path,
) -> Result<TextureSource> {
    let i = image.index();
    let at = Location::file(path);
    let file = path.file_name().unwrap_or_default().to_string_lossy();
    let name = match image.name() {
        Some(n) => format!("{file}: image {i} `{n}`"),
        None => format!("{file}: image {i}"),
    };
    match image.source() {
        ::gltf::image::Source::View { view, .. } => {
            let bytes = buffers
                .get(view.buffer().index())
                .and_then(|b| b.get(view.offset()..view.offset().checked_add(view.length())?))
                .ok_or_else(|| {
                    Error::invalid(
                        at.clone(),
                        format!("image {i}: its bufferView lies outside its buffer"),
                    )
                })?
                .to_vec();
            Ok(TextureSource::Embedded {
                name,
                bytes: Arc::new(bytes),
            })
        }
        ::gltf::image::Source::Uri { uri, .. } => {
            if let Some(rest) = uri.strip_prefix("data:") {
                let bytes = decode_data_uri(rest)
                    .map_err(|m| Error::invalid(at, format!("image {i}: {m}")))?;
                return Ok(TextureSource::Embedded {
                    name,
                    bytes: Arc::new(bytes),
                });
            }
            let dir = path.parent().unwrap_or(Path::new("."));
            let file = external_path(uri, dir)
                .map_err(|m| Error::invalid(at.clone(), format!("image {i}: {m}")))?;
            if !file.is_file() {
                return Err(Error::invalid(
                    at,
                    format!(
                        "image {i}: the texture file {} does not exist",
                        file.display()
                    ),
                ));
            }
            Ok(TextureSource::File(file))
        }
    }
}

/// Checks that `acc` is a plain (non-sparse) accessor of one of the
/// `kinds` whose every element lies inside its buffer view; `what` names it
/// in the error (`POSITION`, `indices`, ...).
pub(super) fn check_accessor(
    acc: &Accessor,
    what: &str,
    dims: Dimensions,
    kinds: &[DataType],
    at: &Location,
) -> Result<()> {
    let i = acc.index();
    let bad = |m: String| {
        Err(Error::invalid(
            at.clone(),
            format!("{what} (accessor {i}): {m}"),
        ))
    };
    if acc.sparse().is_some() {
        return bad("sparse accessors are not supported".into());
    }
    if acc.dimensions() != dims || !kinds.contains(&acc.data_type()) {
        return bad(format!(
            "is {:?} of {:?}; expected {dims:?} of one of {kinds:?}",
            acc.dimensions(),
            acc.data_type()
        ));
    }
    let Some(view) = acc.view() else {
        return bad("has no buffer view".into());
    };
    if acc.count() == 0 {
        return bad("has no elements".into());
    }
    let size = acc.size();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return bad(format!(
            "its buffer view's byteStride {stride} is smaller than one element ({size} bytes)"
        ));
    }
    let end = acc.offset() as u128 + stride as u128 * (acc.count() as u128 - 1) + size as u128;
    if end > view.length() as u128 {
        return bad(format!(
            "{} elements read {end} bytes, past the end of buffer view {} ({} bytes; accessor out of range)",
            acc.count(),
            view.index(),
            view.length()
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_rfc_4648_vectors() {
        for (text, bytes) in [
            ("", ""),
            ("Zg==", "f"),
            ("Zm8=", "fo"),
            ("Zm9v", "foo"),
            ("Zm9vYg==", "foob"),
            ("Zm9vYmE", "fooba"),
            ("Zm9vYmFy", "foobar"),
        ] {
            assert_eq!(base64(text).unwrap(), bytes.as_bytes(), "{text}");
        }
        assert!(base64("Zm9v!").is_none());
        assert!(base64("Z").is_none());
        assert!(base64("Zg=a").is_none());
    }

    #[test]
    fn data_uris_and_escaped_paths() {
        assert_eq!(
            decode_data_uri("application/octet-stream;base64,AAEC").unwrap(),
            vec![0, 1, 2]
        );
        assert!(decode_data_uri("nocomma").is_err());
        assert_eq!(
            external_path("my%20tex.png", Path::new("d")).unwrap(),
            Path::new("d/my tex.png")
        );
        assert!(external_path("http://x/y.bin", Path::new("d")).is_err());
    }
}
