"""The shared YAML reader: problems with their lines and keys, allowed and repeated keys."""
from buoy_control.yaml_reader import child, compose, key_line, Problem, YamlReader


def test_text_that_is_not_yaml_is_one_problem_on_its_line():
    loader, root, problems = compose('a: 1\nb: [2\n')
    assert loader is None and root is None
    assert len(problems) == 1 and problems[0].line == 3
    assert problems[0].message.startswith('not valid YAML')
    assert compose('')[1] is None and compose('')[2] == []


def test_a_mapping_keeps_its_allowed_keys_and_names_the_others_with_their_lines():
    loader, root, _ = compose('name: x\ncolour: blue\nname: y\nsection: {a: 1}\n')
    reader = YamlReader(loader)
    items = reader.mapping(root, '', allowed=('name', 'section'))
    assert list(items) == ['name', 'section']
    assert reader.value(items['name'][1]) == 'x'
    assert reader.problems == [
        Problem(2, 'colour', 'unknown key (allowed: name, section)'),
        Problem(3, 'name', 'duplicate key (first on line 1)')]
    assert reader.mapping(child(root, 'colour'), 'colour') is None
    assert reader.problems[-1] == Problem(2, 'colour', "must be a mapping, got string 'blue'")
    assert key_line(root, 'section') == 4 and key_line(root, 'absent') == 1
