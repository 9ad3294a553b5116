"""BUOY_DDS: which environment each network mode gives a process (before rclpy starts)."""
import os
import xml.etree.ElementTree as ElementTree

from buoy_runtime.dds import apply_network_mode, loopback_profile, PROFILE_VARIABLE
import pytest

PROFILE_NAMESPACE = '{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}'


@pytest.mark.parametrize('value', [None, '', 'loopback'])
def test_loopback_is_the_default_and_sets_the_profile_over_any_other(value):
    environ = {PROFILE_VARIABLE: '/somewhere/else.xml', 'ROS_STATIC_PEERS': '10.0.0.7',
               'ROS_DISCOVERY_SERVER': '10.0.0.8:11811', 'ROS_DOMAIN_ID': '7'}
    if value is not None:
        environ['BUOY_DDS'] = value
    assert apply_network_mode(environ) == 'loopback'
    assert environ[PROFILE_VARIABLE] == loopback_profile()
    assert environ['SKIP_DEFAULT_XML_FILE'] == '1'
    assert os.path.isfile(environ[PROFILE_VARIABLE])
    assert 'ROS_STATIC_PEERS' not in environ and 'ROS_DISCOVERY_SERVER' not in environ
    assert environ['ROS_DOMAIN_ID'] == '7'


def test_multihost_drops_an_inherited_loopback_profile_and_keeps_the_rest():
    environ = {'BUOY_DDS': 'multihost', PROFILE_VARIABLE: loopback_profile(),
               'ROS_STATIC_PEERS': 'shore.local'}
    assert apply_network_mode(environ) == 'multihost'
    assert environ == {'BUOY_DDS': 'multihost', 'ROS_STATIC_PEERS': 'shore.local'}


def test_multihost_keeps_a_profile_of_the_users_own():
    environ = {'BUOY_DDS': 'multihost', PROFILE_VARIABLE: '/etc/shore/dds.xml'}
    apply_network_mode(environ)
    assert environ[PROFILE_VARIABLE] == '/etc/shore/dds.xml'


@pytest.mark.parametrize('value', ['Loopback', 'subnet', 'multi-host'])
def test_an_unknown_mode_is_an_error_naming_the_variable_and_the_choices(value):
    environ = {'BUOY_DDS': value}
    expected = f"BUOY_DDS='{value}': expected one of loopback, multihost"
    with pytest.raises(ValueError, match=expected):
        apply_network_mode(environ)
    assert environ == {'BUOY_DDS': value}


def test_the_profile_binds_udp_to_loopback_and_adds_shared_memory_only():
    root = ElementTree.parse(loopback_profile()).getroot()
    transports = {t.findtext(f'{PROFILE_NAMESPACE}transport_id'): t
                  for t in root.iter(f'{PROFILE_NAMESPACE}transport_descriptor')}
    kinds = sorted(t.findtext(f'{PROFILE_NAMESPACE}type') for t in transports.values())
    assert kinds == ['SHM', 'UDPv4']
    udp = next(t for t in transports.values() if t.findtext(f'{PROFILE_NAMESPACE}type') == 'UDPv4')
    assert [a.text for a in udp.iter(f'{PROFILE_NAMESPACE}address')] == ['127.0.0.1']
    participant = root.find(f'.//{PROFILE_NAMESPACE}participant')
    assert participant.get('is_default_profile') == 'true'
    assert participant.findtext(f'.//{PROFILE_NAMESPACE}useBuiltinTransports') == 'false'
    locators = [a.text for a in participant.iter(f'{PROFILE_NAMESPACE}address')]
    assert locators and set(locators) == {'127.0.0.1'}
    assert participant.find(f'.//{PROFILE_NAMESPACE}metatrafficMulticastLocatorList') is None
