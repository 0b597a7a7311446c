//! The part of a MoveIt SRDF this project reads: `<disable_collisions link1="A" link2="B"/>`,
//! the link pairs that are never self-collision checked. Every other SRDF element (groups,
//! end effectors, virtual joints, named states) is skipped.
//!
//! Parsed with `quick-xml`; malformed XML, an element without `link1`/`link2`, or a link the
//! URDF does not have is an error naming the SRDF file, the line and the value.

use std::collections::HashSet;

use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};

use super::RobotError;

/// One `<disable_collisions>` pair as written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DisabledPair {
    /// `link1`.
    pub link1: String,
    /// `link2`.
    pub link2: String,
    /// `reason` (e.g. `"Adjacent"`, `"Never"`), empty when absent.
    pub reason: String,
    /// 1-based line of the element in the SRDF file.
    pub line: usize,
}

fn srdf_error(source: &str, message: String) -> RobotError {
    RobotError::Description {
        source_name: source.to_string(),
        message,
    }
}

fn line_of(text: &str, byte: u64) -> usize {
    let end = (byte as usize).min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

fn attribute(
    e: &BytesStart<'_>,
    key: &str,
    source: &str,
    line: usize,
) -> Result<Option<String>, RobotError> {
    let bad = |m: String| srdf_error(source, format!("line {line}: {m}"));
    match e.try_get_attribute(key) {
        Ok(Some(a)) => a
            .unescape_value()
            .map(|v| Some(v.trim().to_string()))
            .map_err(|err| bad(format!("attribute `{key}`: {err}"))),
        Ok(None) => Ok(None),
        Err(err) => Err(bad(format!("malformed attributes: {err}"))),
    }
}

/// Reads every `<disable_collisions>` element of SRDF text; `source` labels errors.
pub fn parse_disabled_pairs(text: &str, source: &str) -> Result<Vec<DisabledPair>, RobotError> {
    let mut reader = Reader::from_str(text);
    let mut pairs = Vec::new();
    let mut saw_robot = false;
    loop {
        let at = reader.buffer_position();
        let event = reader.read_event().map_err(|e| {
            let line = line_of(text, reader.error_position());
            srdf_error(source, format!("line {line}: malformed SRDF XML: {e}"))
        })?;
        match event {
            Event::Start(e) | Event::Empty(e) => {
                let line = line_of(text, at);
                match e.name().as_ref() {
                    b"robot" => saw_robot = true,
                    b"disable_collisions" => {
                        let get = |k| attribute(&e, k, source, line);
                        let (Some(link1), Some(link2)) = (get("link1")?, get("link2")?) else {
                            return Err(srdf_error(
                                source,
                                format!(
                                    "line {line}: <disable_collisions> needs both `link1` and `link2`"
                                ),
                            ));
                        };
                        let reason = get("reason")?.unwrap_or_default();
                        pairs.push(DisabledPair {
                            link1,
                            link2,
                            reason,
                            line,
                        });
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !saw_robot {
        return Err(srdf_error(
            source,
            "not an SRDF: no <robot> element".to_string(),
        ));
    }
    Ok(pairs)
}

/// Checks that every pair names links of the URDF (`links`); the error names the pair's line,
/// the unknown link and the URDF.
pub fn check_links(
    pairs: &[DisabledPair],
    links: &HashSet<&str>,
    source: &str,
    urdf: &str,
) -> Result<(), RobotError> {
    for p in pairs {
        for (key, link) in [("link1", &p.link1), ("link2", &p.link2)] {
            if !links.contains(link.as_str()) {
                return Err(srdf_error(
                    source,
                    format!(
                        "line {}: <disable_collisions {key}=\"{link}\">: the URDF {urdf} has no link '{link}'",
                        p.line
                    ),
                ));
            }
        }
    }
    Ok(())
}
