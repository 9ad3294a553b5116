"""buoy_runtime.parameters: descriptors with ranges, declaration, errors naming the parameter."""
from buoy_runtime import parameters
import pytest
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.parameter import Parameter

SPECS = (
    parameters.floating('gain', 0.5, 'Proportional gain, 1/s', 0.0, 2.0),
    parameters.integer('count', 3, 'Samples averaged', 1, 10),
    parameters.text('name', 'left', 'Which wing', read_only=True),
    parameters.flag('enabled', True, 'Whether to act'),
    parameters.text_list('topics', [], 'Topics to watch'),
)


@pytest.fixture
def make_node(ros_node):
    created = []

    def make(**overrides):
        node = rclpy.create_node(
            'parameters_under_test', context=ros_node.context, parameter_overrides=[
                Parameter(name, value=value) for name, value in overrides.items()])
        created.append(node)
        return node
    yield make
    for node in created:
        node.destroy_node()


def test_declare_returns_defaults_and_overrides_with_descriptors(make_node):
    node = make_node(gain=1.5, topics=['/a', '/b'])
    values = parameters.declare(node, SPECS)
    assert values == {'gain': 1.5, 'count': 3, 'name': 'left', 'enabled': True,
                      'topics': ['/a', '/b']}
    descriptor = node.describe_parameter('gain')
    assert descriptor.description == 'Proportional gain, 1/s'
    bounds = descriptor.floating_point_range[0]
    assert (bounds.from_value, bounds.to_value) == (0.0, 2.0)
    assert node.describe_parameter('count').integer_range[0].to_value == 10
    assert node.describe_parameter('name').read_only
    assert parameters.declare(make_node(), SPECS)['topics'] == [], \
        'an empty list stays a string list'


@pytest.mark.parametrize('overrides, named', [
    ({'gain': 2.5}, 'gain'),         # out of range
    ({'count': 0}, 'count'),
    ({'count': 2.0}, 'count'),       # wrong type
    ({'enabled': 'yes'}, 'enabled'),
])
def test_a_bad_override_raises_naming_the_parameter(make_node, overrides, named):
    node = make_node(**overrides)
    with pytest.raises(ParameterException, match=named):
        parameters.declare(node, SPECS)


def test_later_sets_obey_range_and_read_only(make_node):
    node = make_node()
    parameters.declare(node, SPECS)
    assert node.set_parameters([Parameter('gain', value=1.0)])[0].successful
    assert node.get_parameter('gain').value == 1.0
    out_of_range = node.set_parameters([Parameter('gain', value=3.0)])[0]
    assert not out_of_range.successful and node.get_parameter('gain').value == 1.0
    read_only = node.set_parameters([Parameter('name', value='right')])[0]
    assert not read_only.successful and 'read-only' in read_only.reason
    assert node.get_parameter('name').value == 'left'


def test_require_names_the_parameter_and_the_problem():
    parameters.require(True, 'gain', 'unused')
    with pytest.raises(parameters.ParameterError) as error:
        parameters.require(False, 'min_angle', "(1.0) must be below 'max_angle' (-1.0)")
    assert str(error.value) == "parameter 'min_angle' (1.0) must be below 'max_angle' (-1.0)"
    assert error.value.name == 'min_angle'
    assert isinstance(error.value, ValueError)
