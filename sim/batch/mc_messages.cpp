// The batch's MPI messages as text (see mc_messages.h).
#include "sim/batch/mc_messages.h"

#include <charconv>
#include <sstream>

namespace fasp::sim::internal {

std::string EncodeWorkerMessage(const WorkerMessage& m) {
  return "threads " + std::to_string(m.threads) + (m.final ? " final\n" : " more\n") +
         results::EncodeRecordMessage(m.solves, m.records);
}

bool DecodeWorkerMessage(const std::string& text, WorkerMessage* m) {
  const std::size_t eol = text.find('\n');
  if (eol == std::string::npos) return false;
  std::istringstream head(text.substr(0, eol));
  std::string word, kind, rest;
  if (!(head >> word >> m->threads >> kind) || (head >> rest) || word != "threads" || m->threads < 1)
    return false;
  if (kind != "more" && kind != "final") return false;
  m->final = kind == "final";
  m->records.clear();
  return results::DecodeRecordMessage(text.substr(eol + 1), &m->solves, &m->records);
}

std::string EncodeWork(const std::vector<int>& runs) {
  if (runs.empty()) return "stop";
  std::string out;
  for (int i : runs) out += std::to_string(i) + ' ';
  return out;
}

bool DecodeWork(const std::string& text, std::vector<int>* runs) {
  runs->clear();
  if (text == "stop") return true;
  const char* p = text.data();
  const char* end = p + text.size();
  while (p < end) {
    int i = 0;
    const auto [q, ec] = std::from_chars(p, end, i);
    if (ec != std::errc() || q == end || *q != ' ' || i < 0) return false;
    runs->push_back(i);
    p = q + 1;
  }
  return !runs->empty();
}

}  // namespace fasp::sim::internal
