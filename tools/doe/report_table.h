// A table of a report as `doe run` and `doe score` print it: a Markdown table for summary.md and an
// HTML table for report.html, from the same cells.
#pragma once

#include <string>
#include <vector>

namespace doe::cli {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::string Markdown(const Table& t);
// `id`: the table element's id attribute.
std::string Html(const Table& t, const std::string& id);

}  // namespace doe::cli
