#pragma once
// The page of `sera report`: one self-contained HTML file that opens offline.
// Its data go in as JSON inside <script type="application/json">, its styles
// and its drawing script (report.js, inline SVG, no library) inline, its
// pictures as data: URLs; a Content-Security-Policy meta tag forbids every
// request, so a stray one fails in the browser and shows as a console error.
//
// Every string from a run folder is data: HtmlEscape for the few places the
// page's own markup holds one (the title), ScriptJson for the data block
// (which escapes <, >, & and U+2028/9, so "</script>" in a config value
// cannot end the script). report.js puts text into the page with textContent.
//
//   nlohmann::json data = {{"kind", "tune"}, {"meta", {{"title", title}}}, ...};
//   const std::string html = ReportPageHtml(title, data);

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace sera::toolbox {

/// The Content-Security-Policy of every report page: nothing may be fetched;
/// images only from data: URLs, styles and scripts only inline.
inline constexpr const char* kReportContentSecurityPolicy =
    "default-src 'none'; img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'";

/// `text` with & < > " ' as character references, for HTML text and
/// attribute values.
std::string HtmlEscape(std::string_view text);

/// `data` as JSON safe inside a <script> element: <, >, & and the line
/// separators U+2028, U+2029 written as \u escapes (JSON.parse reads them
/// back unchanged); invalid UTF-8 replaced by U+FFFD.
std::string ScriptJson(const nlohmann::json& data);

/// `bytes` in base64 (RFC 4648, padded), for data: URLs.
std::string Base64(std::string_view bytes);

/// The whole page: doctype, CSP, title, style, the data block and the script.
/// `data` must hold "kind" (tune, compare, study, analysis, validation) and
/// "meta" (title, run_dir, command, version, written, ...), which report.js reads.
std::string ReportPageHtml(const std::string& title, const nlohmann::json& data);

/// report.js and report.css, compiled in (report_assets.cc.in).
const char* ReportScript();
const char* ReportStyle();

}  // namespace sera::toolbox
