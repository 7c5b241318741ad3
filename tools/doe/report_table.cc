#include "tools/doe/report_table.h"

#include "tools/doe/svg_plot.h"

namespace doe::cli {

std::string Markdown(const Table& t) {
  std::string md = "|", rule = "|";
  for (const std::string& h : t.header) md += " " + h + " |", rule += "---|";
  md += "\n" + rule + "\n";
  for (const auto& row : t.rows) {
    md += "|";
    for (const std::string& cell : row) md += " " + cell + " |";
    md += "\n";
  }
  return md;
}

std::string Html(const Table& t, const std::string& id) {
  std::string h = "<table id=\"" + id + "\"><tr>";
  for (const std::string& head : t.header) h += "<th>" + XmlEscape(head) + "</th>";
  h += "</tr>\n";
  for (const auto& row : t.rows) {
    h += "<tr>";
    for (const std::string& cell : row) h += "<td>" + XmlEscape(cell) + "</td>";
    h += "</tr>\n";
  }
  return h + "</table>\n";
}

}  // namespace doe::cli
