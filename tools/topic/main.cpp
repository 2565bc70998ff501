// coplan-topic: inspect and poke coplan topics, like `ros2 topic`.
#include <CLI/CLI.hpp>

#include "topic_tool.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Inspect coplan DDS topics", "coplan-topic"};
  app.require_subcommand(1);
  coplan::TopicArgs a;
  auto* echo = app.add_subcommand("echo", "print received samples as JSON lines");
  echo->add_option("topic", a.topic, "topic, e.g. Measurement or coplan/Measurement")->required();
  echo->add_option("--count", a.count, "stop after N samples")->check(CLI::NonNegativeNumber);
  echo->add_option("--timeout", a.timeout_s, "give up after S seconds (exit 1)")->check(CLI::NonNegativeNumber);
  coplan::AddTransportOptions(*echo, &a.transport);
  echo->add_option(
      "--identity", a.transport.identity,
      "with --security: the identity to use (default coplan-topic, the operator: reads every topic, writes none)");
  auto* pub = app.add_subcommand("pub", "publish one sample given as JSON");
  pub->add_option("topic", a.topic, "topic")->required();
  pub->add_option("json", a.json, "sample as a JSON object (fields as in the IDL)")->required();
  pub->add_option("--wait-readers", a.wait_readers, "matched readers to wait for")->check(CLI::NonNegativeNumber);
  pub->add_option("--timeout", a.timeout_s, "seconds to wait for readers (default 10)")->check(CLI::NonNegativeNumber);
  coplan::AddTransportOptions(*pub, &a.transport);
  pub->add_option(
      "--identity", a.transport.identity,
      "with --security: the identity to use (default coplan-topic, the operator: reads every topic, writes none)");
  auto* list = app.add_subcommand("list", "list topics discovered on the domain");
  list->add_option("--duration", a.duration_s, "listen for S seconds")->check(CLI::NonNegativeNumber);
  list->add_option("--expect", a.expect, "stop as soon as N topics are known")->check(CLI::NonNegativeNumber);
  coplan::AddTransportOptions(*list, &a.transport);
  list->add_option(
      "--identity", a.transport.identity,
      "with --security: the identity to use (default coplan-topic, the operator: reads every topic, writes none)");
  auto* record = app.add_subcommand("record", "write every topic of a mission to an MCAP file (until SIGINT/SIGTERM)");
  record->add_option("file", a.file, "the MCAP file to write")->required();
  record->add_option("--duration", a.record_s, "stop after S seconds (default: until interrupted)")
      ->check(CLI::NonNegativeNumber);
  record->add_option("--ready-file", a.ready_file, "create this file once every topic's reader exists (coplan-launch)");
  coplan::AddTransportOptions(*record, &a.transport);
  record->add_option("--identity", a.transport.identity, "with --security: the identity to use (default coplan-topic)");
  auto* play = app.add_subcommand("play", "publish a recording's mission topics onto DDS");
  play->add_option("file", a.file, "the MCAP file (coplan-topic record, coplan-launch --record)")
      ->required()
      ->check(CLI::ExistingFile);
  play->add_option("--rate", a.rate, "the recording's pace times R (default 1; 0: as fast as possible)")
      ->check(CLI::NonNegativeNumber);
  play->add_option("--topics", a.topics, "only these topics, comma-separated (e.g. CenterEstimate,Parameters)");
  play->add_option("--wait-readers", a.wait_readers, "readers each topic waits for before the first sample (default 1)")
      ->check(CLI::NonNegativeNumber);
  play->add_option("--timeout", a.timeout_s, "seconds to wait for readers (default 10)")->check(CLI::NonNegativeNumber);
  coplan::AddTransportOptions(*play, &a.transport);
  play->add_option("--identity", a.transport.identity, "with --security: the identity to use");
  return coplan::RunMain(app, argc, argv, [&] {
    if (echo->parsed()) return coplan::TopicEcho(a);
    if (pub->parsed()) return coplan::TopicPub(a);
    if (record->parsed()) return coplan::TopicRecord(a);
    if (play->parsed()) return coplan::TopicPlay(a);
    return coplan::TopicList(a);
  });
}
