//! The JUnit XML report of `raysandbox snapshot --junit FILE`, which CI systems show as
//! test results: one `testcase` per case, a `failure` for each failing, new or broken
//! one, the adapter as a property.

use super::{Metrics, Outcome, Report};

/// The report as JUnit XML.
pub fn to_xml(report: &Report) -> String {
    let seconds: f64 = report.results.iter().map(|r| r.seconds).sum();
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    xml.push_str(&format!(
        "<testsuites>\n  <testsuite name=\"raysandbox snapshot\" tests=\"{}\" failures=\"{}\" errors=\"{}\" time=\"{seconds:.3}\">\n",
        report.results.len(),
        report.results.iter().filter(|r| matches!(r.outcome, Outcome::Fail { .. } | Outcome::Missing)).count(),
        report.results.iter().filter(|r| matches!(r.outcome, Outcome::Error(_))).count(),
    ));
    xml.push_str(&format!(
        "    <properties>\n      <property name=\"adapter\" value=\"{}\"/>\n    </properties>\n",
        escape(&report.adapter)
    ));
    let numbers = |m: &Metrics| {
        format!(
            "FLIP {:.5}, max channel {}, mean {:.5}, over {:.5}",
            m.flip, m.max_channel, m.mean, m.over_fraction
        )
    };
    for r in &report.results {
        let open = format!(
            "    <testcase classname=\"snapshot\" name=\"{}\" time=\"{:.3}\"",
            escape(&r.name),
            r.seconds
        );
        let body = match &r.outcome {
            Outcome::Pass(m) => format!("      <system-out>{}</system-out>\n", escape(&numbers(m))),
            Outcome::Blessed { was } => format!("      <system-out>blessed ({})</system-out>\n", escape(was)),
            Outcome::Fail { metrics, why, files } => {
                let detail = metrics.as_ref().map(|m| format!("{}; ", numbers(m))).unwrap_or_default();
                format!(
                    "      <failure message=\"{}\">{}</failure>\n",
                    escape(why),
                    escape(&format!("{detail}{why}{files}"))
                )
            }
            Outcome::Missing => {
                "      <failure message=\"no golden image\">run with --bless to write it</failure>\n"
                    .to_string()
            }
            Outcome::Error(e) => format!(
                "      <error message=\"{}\">{}</error>\n",
                escape(e.lines().next().unwrap_or("")),
                escape(e)
            ),
        };
        xml.push_str(&format!("{open}>\n{body}    </testcase>\n"));
    }
    xml.push_str("  </testsuite>\n</testsuites>\n");
    xml
}

/// `text` with XML's special characters escaped, for attributes and text alike.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Control characters other than tab and newlines are not allowed in XML 1.0.
            c if (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r') => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::snapshot::CaseResult;

    #[test]
    fn special_characters_are_escaped() {
        assert_eq!(escape("a<b & \"c\" 'd'>\u{1}"), "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt; ");
        let report = Report {
            adapter: "gpu <1>".into(),
            results: vec![CaseResult { name: "x&y".into(), outcome: Outcome::Missing, seconds: 0.5 }],
        };
        let xml = to_xml(&report);
        assert!(xml.contains("name=\"x&amp;y\"") && xml.contains("gpu &lt;1&gt;"), "{xml}");
        assert!(xml.contains("failures=\"1\""), "{xml}");
    }
}
