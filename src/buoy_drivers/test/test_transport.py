"""SerialTransport over loop:// and real ptys: reads, writes, counters, errors naming the port."""
import os
import tty

from buoy_drivers.transport import SerialTransport, TransportError
import pytest


@pytest.fixture
def pty_pair(tmp_path):
    """(master fd, symlink path to the slave), closed after the test."""
    master, slave = os.openpty()
    tty.setraw(slave)
    link = tmp_path / 'device'
    os.symlink(os.ttyname(slave), link)
    fds = [master, slave]
    yield master, str(link), fds
    for fd in fds:
        try:
            os.close(fd)
        except OSError:
            pass


def test_loop_url_echoes_and_counts():
    with SerialTransport('loop://', 9600, timeout=0.05) as port:
        assert port.fileno() is None, 'nothing to wait on: reads wait their timeout'
        port.write(b'$HULC,QRY*00\r\n')
        assert port.read() == b'$HULC,QRY*00\r\n'
        assert port.read() == b'', 'nothing more: a read times out empty'
        assert port.counters.bytes_written == 14
        assert port.counters.bytes_read == 14
        assert port.counters.opens == 1


def test_pty_read_returns_what_the_device_wrote(pty_pair):
    master, link, _ = pty_pair
    with SerialTransport(link, 115200, timeout=0.05) as port:
        assert isinstance(port.fileno(), int)
        os.write(master, b'\x01\x49\x00')
        data = b''
        for _ in range(10):
            data += port.read()
            if len(data) == 3:
                break
        assert data == b'\x01\x49\x00'
        port.write(b'\x01\x30\x04\x00')
        assert os.read(master, 16) == b'\x01\x30\x04\x00'


def test_missing_device_names_the_port(tmp_path):
    port = SerialTransport(str(tmp_path / 'nothing'), 9600)
    with pytest.raises(TransportError, match=r"serial port '.*nothing': no such device"):
        port.open()
    assert not port.is_open
    assert port.counters.open_failures == 1


def test_not_a_serial_device_names_the_port(tmp_path):
    plain = tmp_path / 'plain.txt'
    plain.write_text('not a tty')
    with pytest.raises(TransportError, match=r"serial port '.*plain.txt': cannot open"):
        SerialTransport(str(plain), 9600).open()


def test_read_and_write_on_a_closed_port_name_it():
    port = SerialTransport('loop://', 9600)
    with pytest.raises(TransportError, match="serial port 'loop://': not open"):
        port.read()
    with pytest.raises(TransportError, match='not open'):
        port.write(b'x')


def test_device_closing_its_side_is_an_error_then_reopen_works(pty_pair):
    master, link, fds = pty_pair
    port = SerialTransport(link, 115200, timeout=0.05)
    port.open()
    os.close(master)
    fds.remove(master)
    with pytest.raises(TransportError, match='device gone'):
        for _ in range(5):
            port.read()
    assert port.counters.io_errors == 1
    port.close()
    new_master, new_slave = os.openpty()
    tty.setraw(new_slave)
    fds += [new_master, new_slave]
    os.unlink(link)
    os.symlink(os.ttyname(new_slave), link)
    port.open()
    os.write(new_master, b'back')
    assert port.read() == b'back'
    assert port.counters.opens == 2
    port.close()


def test_symlink_removed_while_open_is_detected(pty_pair):
    _, link, _ = pty_pair
    port = SerialTransport(link, 115200, timeout=0.02)
    port.open()
    os.unlink(link)
    assert port.read() == b'', 'a read times out: it does not look at the path'
    with pytest.raises(TransportError, match='disappeared'):
        port.check_present()
    port.close()


def test_second_open_is_a_noop_and_close_is_idempotent():
    port = SerialTransport('loop://', 9600)
    port.open()
    port.open()
    assert port.counters.opens == 1
    port.close()
    port.close()
    assert not port.is_open


@pytest.mark.parametrize('kwargs, message', [
    ({'port': ''}, 'port must be a non-empty'),
    ({'port': 'loop://', 'baudrate': 0}, 'baudrate'),
    ({'port': 'loop://', 'timeout': 0.0}, 'timeouts'),
])
def test_bad_arguments_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SerialTransport(**kwargs)
