import pytest

from pm_dhj import Pm2PUS2PRS


@pytest.fixture
def model():
    return Pm2PUS2PRS()
