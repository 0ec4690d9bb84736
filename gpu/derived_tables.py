"""The triangle tables gpu/mc_tables.py and gpu/transvoxel_tables.py derive, as tools/derive_tables.py
wrote them: edge indices and triangle counts, one signed byte each, zlib-compressed, in base64. Do not
edit; re-run the tool after changing a derivation (a test fails until then)."""

from __future__ import annotations

import base64
import zlib

import numpy as np


def decode(text: str, shape: tuple[int, ...]) -> np.ndarray:
    """An int32 array of `shape` from its encoded bytes (read-only, as the derived tables are)."""
    raw = zlib.decompress(base64.b64decode(text))
    out = np.frombuffer(raw, dtype=np.int8).astype(np.int32).reshape(shape)
    out.flags.writeable = False
    return out

MC_TABLE = (
    "eNp9V1m2JCkIVXFA3f96qy+BImTV6ffzkllm4s+f+Fc5BXi2X7jyrA9uO//KB9TOae7k6XPuXOdlWTXKL055pWA/sPBs3PLii9qr"
    "th3es6CimQrQd3VP2IvnZqevl2C/l1R7tB9Y4H/tZdby/A90lX8hUP8fS5m7l90Rgp6P/7/yq7sQqP+PZbZcZu4lL5UHJYQA/quK"
    "EwLz/6gAGQ+Y++obs/zmL6BGS2W4eCD9jctozv/Ar/l/KPg/tlMxdi4jc8mVr/9BXvP/UGr/lQBMc3ElAM5f/zX/R4X6/54whF7G"
    "snhyH7O7+AOargRAxhP4vb/VPmL9BxUmf0oANA3BUQHwJV/9/4f8KwGzf0KwBM5rxPp/KiT/V4WUgNi/IZAnCHk7f/eg3/wHFOov"
    "wADCCBiU28ixfjwKwBx55vT6X1FnBMCtoF/z/1Ba/w+2/j8ouN8GrXbptHgQD5SAxnvVRCgGSlNhmAfDYnr9H+xr/wb7gcX6/6DU"
    "2defKv9CYP4fFgjX4kKgzf30W/8flPW/wa//BQVKCAF+NXIjwPsvTwDjHAsMU1tgz0I79m9Ayc/dim0B7X9gDgt424TJ/OQDinIq"
    "5OYHF6pMlVz9B3sn/4Yy+6f+FX4joLZZJ0JQaIX33C0geFBrMv2X0/p/dtrT6mcDdCNgt0Q7dULwDoz8066Xv0EBIT+58fG34QFP"
    "hRLZ6h/wa37r//cEs39GgLcvIaDdOrXe7vxH8lUeXksJNJH0/fTl/70/EOU966/+DyjUX4ABhP7HmAt0nf8Ppfvvwbb/D6rXTD4e"
    "AnXO7PZfYNH+B8dByfTb1C0fnROhfwmv+FSAtMmdAF3sU7d8Lyrs6wFwXWhRv389C5xXlnMCwNlAN/kz/9X/x3Lp9woCgbiS7Tcq"
    "KVO8PwILlYkEULN4IABU2i6sK1mBZu9X4RcC0Kfvd6zJ3/wFlO7fB9v+Pyhd9j6/KaBs/x/Y739BaXLfvrf8H9SxbyVg+/+UANhC"
    "Cfj8iwrL/zkBqPMm3nBBozAm86Jh+2DMRFi2lKruXxptUVvYAgoj/UAM2zefs06Fl5cSAIXJnQBgrGsAUXU/TK5TTqBMCst/QNP2"
    "ZZbcQ8W5QrD8ye9bGFf/wSVPUPuv/lk8d/kNwLfP+/L3wLf/Herb/wGW5n8o/BjL7XupH4+agDKSn6bOH9n/H/3sP2hCcrf19+iy"
    "vPdIWd+v9h8LABsBghq9Nn+PqXyze22K8DWuMPt7b+2xhuvfCkQR+9XsBxbp/w8+IwD4UZy/+L/yocsUMfq5gqr8cv3HNRfOo2CZ"
    "671QnPPn/vAsuv8fP8vyv82v8s3f64Ur3jLqvX+C8W+ebyzbbiPhm/8OtbYUP/JXNIQg2gkgLMhu6XmW3PSe++QdSpNfLP5KfPd/"
    "6Vjf0gJb5WF5g2HfLYDMAxJTeoVsyby/V7793+17DL+xfjEF2nlvdca/+RD935OX/x6s4vxNvvnP73tS8u/vf2n+u/y//E9keM07"
    "P+A/++9Z5D9+T7Nz/nuPS/7X/xvjG1cA73N//CXfwvf4jN/rXNOf//v7D0Rpkdw="
)
MC_COUNTS = (
    "eNp1jksSwCAIQyWB+1+5vMqi49RFzEA+uCIUkoFsDSdwps8ZDwyySj86XKD12fMy7yyMVsq45tXk0tk3dxOt2+Orz9/wdbq93T93"
    "k523/2U0RawHjrcDNQ=="
)

TRANSITION_TABLE = (
    "eNqVXNui4ygMC7cA4fb/XzsrQsuhjW2689ioqnGIEApn/v3b/6vnkeshY4I6fuAJuYYclIBpWV1NyTxAoKRWD9XYH71aDlcOWaoq"
    "XC20GuopYE6v9+PyuupNi9CfLdXNs2nR6I9M1ftzlyS0aPZHoBr9AVWoLMYEHY3+Zf7ISFwz6tDmEHl0rhrIrE02SuiP/Fvr/OGQ"
    "vZ6rmdZ/SjOzCIBoWkSLTh2ZFp0+hjOGaMT7HqMJNY5bf3A86E80xxkPgaeiOZVtzjJ/pKru+fMqqQZ6FvV6XsPPZ8wn1SKQtBpb"
    "B7LDT5f5UX9kJJ6vLdXUHwFpUkOLjChBwAAhSxAwmDzBSBKEeiA/LXSsoD/7cb31R0AO/ZGpVv3hkLM/gm68+iNK0NofjgqYYDYS"
    "lK4QU4hB/zB/JGRMV7yUjkor4X5hRDHXCHCOV76ISQI5iSg7omwMjZ5FE6MCO4sAwJOFX9P8/Lkxkvgs/cHzegq6sQyKliB8f7Qo"
    "KlaCPnkUp2NjaBCNcNItUuEYQ4vV88/FH8/JtGhL0msu1lcrP1+AFH/mcubzEJ6vLdXCwy7xQ59lKiAGVcHkKfTzNdd3gcqf4V7i"
    "iw/FF8vUrGvRZ9XiuHQuOuuN/9lSvXn2/kemuvujW9GqaaU3/kegCm+e0Db+R75f6/yR/MbtfwSqhYd1Qav/4aie8+dZ1Zf/Ialu"
    "QMEVU7zxpzmJoYUTX421xG4mGL8BQMFwCobD+p+BqaV3qcIFUWZ74dnMH7mquz+xlahad0ExHOqheH/13F0ymahqYFrZ+J//oxvs"
    "Ej/8z8/zkF3i5/ouUN1r93rfD/Xw7ev6zlHhY0gQ1KcV1gXNx1OwLlN/ZP+zpVr1Z+t/BN0Y/keWoLU/HNW7z9pAgszG//ymG6wL"
    "Wv2PcL+m/gCvscrr74X+y/+QVKv/4Ray1f9w9QAzvt7K2VASpdIYLx72UEsKJaYSi2V0IxX4lsL6nyEX0wLVSEjQJw/j/Rbl4Ywi"
    "/A9GxlW71nNWyQVtSfDPRfvj/ktG4vnaUs39l4Ac+ixTrft3DjnXd4EKl7YREPYm+3G9918Ccuy/ZKp1/8UhZ/4jUH3lPyRyzX84"
    "qjX/4TBwDs5o6/b7Lxlp+7VNBHTvvyyQ1bIpx/Q/wm995T8kEh9h2Xamadd0o3dhA+Bata7vwizpIU8PJm9N8Ia/7+ugaP0ZJKfv"
    "LTrN8QOPEv2PVNU9fzoVrldLR0B/9dz+5zSE/oAErWnVNcdaIKyzP+jGK9yQn68t1Zr/sPP5vb4LVF/5D4lc13eOas1/OMwIbX7Q"
    "jU2LZv4jUH3lP9y4Zv4j9PAr/3kiv/If7rfW/IfEYH1PeISTJEEz/xGQ/VNcg6u52AjolT+/kU/zM3hceolG0HS+AQwKASw4NgJa"
    "ebgICABZfEZ/XIIF8gFPfLCcbgwYEHjeyRT66s/X4dJh3eEtbhmZ9/bnvbqUa8qJycfuSoJ9DZ9MyeB/cBVsfXDNcmPv11r2Np+e"
    "joC2JD0DgYvy8EhO2n+52EFiBITna0v1yUOnHEOfZaq+P3Xv/ak/40nsT+f6LlCt+Q+HuWve5TY3Ro6A+v5rR7XwbPIxmWr0BwBh"
    "//WX//BU4d3n0GKIXM0GFqL0sEX7usEAws0ifBmwmW9oMt9wr3DDn3qTj4lV3f35KOm5/+pfqwUwXdgXYSgDADnf6Pude1yh8vt3"
    "twl/BkYOf9b+CM/yX/7DVzX6g4slsPnqqx4+/BkYuTnD//xP3aBTjuF/ZKqn/jyp5vouUL1yiZuNi4DW9Z2jGgxyBLQ+nmxus+iP"
    "kI9tqb70R87HBN145T+iBH3kPwzV0mc2AiouYe0uKdQCo05L0MDA/JTEStD7eU8dxLggXJ3hBidBgwe6ILggfx7aH0Efqj9f3cX8"
    "wvN0QaiB+zqZ/yT2udiEPxNTLlWLqorJn90m/Bl6GO4+93uWWP+zHVe/no/UjpKOWuh6tiQdk1zZYYZ/lpF4vrZUc/8lIHEllXyl"
    "fGW2h8BcqVylqgvW91DU2CePcAoI9ZQKC5RKwI1z3P5rP673/ktAjv2XTLXuvzjk2h/uvTkwoCpQuaKvpNVF6M9Xf0gqdAYw9AZt"
    "4l7BjzdHm3Et53845Hz/JVB9nf8hkWt/uHdtz/lDvv+aVOaiTwH1Pp9/fTYX8XPzpI00rs/zPyRyPf/DUa3nf36bP/QpoI/+LAeB"
    "1getnyf4bNEzApo8o7CL8lrtMqUZV8xef0Rk158d1Z/+8Mj+aYGjE8//dEyfOaYSb75Wnu35nxrAJNXcRWM7rqk/PPKlPyLVh/4w"
    "yNkf6fzP6M9dFdeitT/s+Z+3jgnvv6KDsWzt6i9SuLM9Y/7ISFzVEX4DAKUbHQEN/flCZq0oHjb8Ge+/VIh3PX0WxUrs3yePdP7n"
    "rT8Asus7zGHr+U8JMH5wkrRurM0hDyKefxgVG30K6HX+54bFRp8CwlVU4UsPbYTzP6Aqla72ycOd/9mSDP/TnK1Nem8+MIDk5rOn"
    "I6Dhf2QqALDZsT44G5oLuREpB74MDldzcqwLgn+2/nD2SO640qGug1y7Q3L4JRAGC89JCNGd/7xgPli5P9WyuQ0wzurmdG5sBLT2"
    "h6P65KEjIACS66ttp6j50kSLJoZ0PhzP0yiiOQMW0ub8j3zrn/OHPm/z9j8c1YOHOAX0nD/P33rOH7KeL6qnC7L+dPZM7rzSeZ20"
    "/8F+Z7nv9HkbAOAxcHF5Lg5+Hr6M0PMV/MDkZrONOdJBEH4IJaEOG9kHbZz5sVF6xGruv475kWxM8DbJUF5LujrvF0aFu4oF1zFJ"
    "ES7lZoyzuCUG990QEoTna0uFz7GkyxJkbsUwtprKuqBZCXny58nDuSBU4kNnAh+/fvWaN7pxY2QJGv5QpnrwEBKEWvFNq6UWAWKc"
    "NpptzpOHbNHgCeKfV8ybHh3rbfA5nu9+1iSyC9knT1/in2eh8XnG0t/v7GlPHa0mvU2IX+uOIjEquClEyh3cOhgdewparmRiMPwK"
    "VxNOwSMNzQGYx6imjtr6U8/BZn+E+3XWl+0RYEqsZNUfGbYluTWzm7WyeW8+wg0Jea/vG6ol/2GR0RZclCOgK0V1RSAl/7zwcBHQ"
    "Z/5D13OHNrtx/eU/LPKd/0hUn/kPjfzqD7l1+ujPXduzRc/+PKnQmQETIqCW+j5xvEuyRYvzR0L2j7C5SFDgzf4LyEEFoucRaPAD"
    "gGuAcLNoxXBB4l1Plx1h7R6bL9vDH+H9l/e2773CPbpArcv+HlEzfacGYPXE/su/R+0Lewqov+y+MRgcdwoI9ZjQSwIR1yIM5zLh"
    "Ct32gLNQnhYfz80XN3x8zn19nYcjaohSbnPv30Uknq8t1dQfAYlL/VMxAnpjpAho8ggR0FvBQqxYtQ2X/+zH9dYfATn0R6Za9YdD"
    "rv3hcpu//vAR0Fd/SKqBkSMgrN0NktJY8VnyQwn50h8+/Fn1hwt/pm4I4c/AoBAViirs+4upP+K6/NIfaX3/yH+YvwPq91oSn4EB"
    "x3BBBS6oHAyPKk35oqpXuSpBN7jw553/bHRj1R9+Xd6QDP9TW6zRy5h8n7TJUTr/s6X65KHzDSy50ddY8xV3/oc5+fPk4fwPMOHm"
    "CfzfBr4HJZ3/AaZFKfz57I+QI8Wo+1kbMhmbNeP7UUstAuaKUvjz5CFbNPrDnfyZ/gcL972/YM//AJNv52M0u3/Hl4f5GbsM8vzP"
    "AGCLIZz/wa8kc+dans3HRiXJeOy/kqfzDXwdWwyUIXgblCFcXd53s85n7SEZ+3yNfW7BBEwW/3Yb9eB2wZikym4xVv8j77/k4W+b"
    "09e4/pD2xCY2OQPZSFD3PzuqBw/xlA3RAEryP7fymCjlG8F0/enOprL+pwuPZ53PWvNGN0Y+BgkyYv68oxoAWYLwKyMxxk+x+Vjc"
    "hD9fPJxFBCbs/m+Nd7jBis/0SE1L7y+6/lyS+Mx8QxCff69zOxv/s57/EXiG/kge4Nz/3yzb8GfNf0TMRnxmf+R6Zv4jYFT44f/S"
    "yVIlv//7D9Kk64o="
)
TRANSITION_COUNTS = (
    "eNptkVkOAzEIQ6cshtz/wrVBais1PyPGOA+cPPZyC/f5ZsR8kak6C3HRkRWhGpH+0Z1+Kuqiq1RX9XYLmC4oq3sA1R3ldz794nfl"
    "RSchxSEBN37UaS6Yzn//2QfcB2I29dnPYXc+/eKfhnTtN6kxc1v55VH+PUV8biKl6z6lWUeO2ZZYyF8upirtF8b4/3NJWH5j+d+5"
    "6+NGrnoIuS+xt18++YvXqfzhr32tVF76YaFT1H2m2/MGIK4KTQ=="
)
