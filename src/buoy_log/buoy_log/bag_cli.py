"""
`bag info|plot|summary|export|recover BAG`: inspect, summarise, plot, export, repair bags.

No ROS needs to be running.

Exit codes: 0 everything fine; 1 a problem with the input (each on one stderr line naming the
file; everything readable is still shown / written); 2 usage.
"""
import argparse
import csv
import datetime
import json
from pathlib import Path
import sys

from .decode import DecodeError, Decoders, flatten
from .reader import BagError, BagReader
from .recover import recover_bag
from .summary import format_summary, summarize


def _stamp(ns):
    moment = datetime.datetime.fromtimestamp(ns / 1e9, tz=datetime.timezone.utc)
    return (f"{moment.strftime('%b %d %Y %H:%M:%S')}.{ns % 1_000_000_000:09d} UTC "
            f'({ns // 1_000_000_000}.{ns % 1_000_000_000:09d})')


def _size(nbytes):
    for unit in ('B', 'KiB', 'MiB', 'GiB'):
        if nbytes < 1024 or unit == 'GiB':
            return f'{nbytes:.1f} {unit}' if unit != 'B' else f'{nbytes} B'
        nbytes /= 1024
    return ''


def info_text(reader):
    """Return what `ros2 bag info` shows, from the files' real contents."""
    scans = reader.scans()
    topics, counts, _ = reader.topics(scans)
    firsts = [s.first_time for s in scans if s.first_time is not None]
    lasts = [s.last_time for s in scans if s.last_time is not None]
    start, end = (min(firsts), max(lasts)) if firsts else (0, 0)
    lines = [
        f"{'Files:':<19}{reader.files[0].name}",
        *[' ' * 19 + f.name for f in reader.files[1:]],
        f"{'Bag size:':<19}{_size(sum(f.stat().st_size for f in reader.files))}",
        f"{'Storage id:':<19}mcap",
        f"{'Duration:':<19}{(end - start) / 1e9:.9f}s",
        f"{'Start:':<19}{_stamp(start)}",
        f"{'End:':<19}{_stamp(end)}",
        f"{'Messages:':<19}{sum(counts.values())}",
    ]
    width = max((len(n) for n in topics), default=0)
    for i, name in enumerate(sorted(topics)):
        topic = topics[name]
        head = 'Topic information: ' if i == 0 else ' ' * 19
        lines.append(f'{head}Topic: {name:<{width}} | Type: {topic.type or "(unknown)"} | '
                     f'Count: {counts.get(name, 0)} | Serialization Format: '
                     f'{topic.serialization_format}')
    if not topics:
        lines.append('Topic information: (none)')
    return '\n'.join(lines)


def csv_name(topic):
    """Return the CSV file name of ``topic`` ('/a/b' -> 'a.b.csv')."""
    return topic.strip('/').replace('/', '.') + '.csv'


def export_csv(reader, out_dir):
    """One CSV per topic (flattened fields); returns {topic: rows written}."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    topics, _, definitions = reader.topics()
    decoders = Decoders(definitions)
    writers, files, rows, unusable = {}, {}, {}, set()
    try:
        for message in reader.messages():
            if message.topic in unusable:
                continue
            try:
                fields = flatten(decoders.decode(message.type, message.data))
            except DecodeError as error:
                reader.problems.append(f'{reader.path}: topic {message.topic}: {error}')
                unusable.add(message.topic)
                continue
            if message.topic not in writers:
                stream = open(out_dir / csv_name(message.topic), 'w', newline='', encoding='utf-8')
                files[message.topic] = stream
                writers[message.topic] = csv.DictWriter(
                    stream, ['log_time_ns', 'publish_time_ns', *fields], extrasaction='ignore')
                writers[message.topic].writeheader()
                rows[message.topic] = 0
            writers[message.topic].writerow(
                {
                    'log_time_ns': message.log_time,
                    'publish_time_ns': message.publish_time,
                    **fields,
                }
            )
            rows[message.topic] += 1
    finally:
        for stream in files.values():
            stream.close()
    return rows


def _report_problems(reader_problems):
    for problem in reader_problems:
        print('bag: ' + ' '.join(problem.split()), file=sys.stderr)
    return 1 if reader_problems else 0


def run_info(args):
    """``bag info``: print duration, topics, types and counts."""
    reader = BagReader(args.bag)
    print(info_text(reader))
    return _report_problems(reader.problems)


def run_export(args):
    """``bag export``: write one CSV file per topic into ``--csv``."""
    reader = BagReader(args.bag)
    for topic, count in sorted(export_csv(reader, args.csv).items()):
        print(f'{Path(args.csv) / csv_name(topic)}: {count} rows')
    return _report_problems(reader.problems)


def run_plot(args):
    """``bag plot``: write the PNG figures into ``--out``."""
    from .plot import plot_bag  # matplotlib is loaded only for plots
    reader = BagReader(args.bag)
    written, notes = plot_bag(reader, args.out)
    for path in written:
        print(path)
    for note in notes:
        print(f'note: {note}')
    return _report_problems(reader.problems)


def run_summary(args):
    """``bag summary``: print what the mission did (and ``--json`` it)."""
    reader = BagReader(args.bag)
    summary = summarize(reader)
    print(format_summary(summary))
    if args.json:
        Path(args.json).write_text(json.dumps(summary, indent=2) + '\n')
        print(f'{args.json}: written')
    return _report_problems(reader.problems)


def run_recover(args):
    """``bag recover``: rewrite damaged files and the metadata."""
    report = recover_bag(args.bag)
    for problem in report.problems:
        print(f'bag: found: {problem}', file=sys.stderr)
    for name, count in report.rewritten.items():
        print(
            f'{name}: rewritten whole, {count} messages recovered '
            f'(original kept as {name}.damaged)'
        )
    if report.metadata_written:
        print(f'{Path(args.bag) / "metadata.yaml"}: rewritten from the files')
    if not report.changed:
        print(f'{args.bag}: nothing to recover, the bag is whole')
    return 0


def parser():
    """Return the argument parser of the ``bag`` command and its subcommands."""
    top = argparse.ArgumentParser(prog='bag', description=__doc__.splitlines()[0])
    commands = top.add_subparsers(dest='command', required=True)
    info = commands.add_parser('info', help='duration, topics, types and message counts')
    info.add_argument('bag', help='bag directory or .mcap file')
    info.set_defaults(run=run_info)
    plot = commands.add_parser('plot', help='PNG figures of a mission log')
    plot.add_argument('bag', help='bag directory or .mcap file')
    plot.add_argument('--out', default='plots', help='output directory (default: %(default)s)')
    plot.set_defaults(run=run_plot)
    export = commands.add_parser('export', help='one CSV file per topic')
    export.add_argument('bag', help='bag directory or .mcap file')
    export.add_argument('--csv', required=True, metavar='DIR', help='output directory')
    export.set_defaults(run=run_export)
    summary = commands.add_parser('summary', help='what a mission did: phases, depth, yos, aborts')
    summary.add_argument('bag', help='bag directory or .mcap file')
    summary.add_argument('--json', metavar='FILE', help='also write the summary as JSON')
    summary.set_defaults(run=run_summary)
    recover = commands.add_parser('recover', help='make a bag whole after a crash or power cut')
    recover.add_argument('bag', help='bag directory or .mcap file')
    recover.set_defaults(run=run_recover)
    return top


def main(argv=None):
    """Run the ``bag`` command; return the exit status (1 on a bag error)."""
    args = parser().parse_args(argv)
    try:
        return args.run(args)
    except BagError as error:
        print(f'bag: {error}', file=sys.stderr)
        return 1
    except OSError as error:
        print(f'bag: {error.filename or args.bag}: {error.strerror or error}', file=sys.stderr)
        return 1


if __name__ == '__main__':
    sys.exit(main())
