// One event stream from /events for every tab of the monitor in this browser (a
// SharedWorker): a browser opens at most six HTTP/1.1 connections to a server, and each
// EventSource holds one, so a seventh tab of its own could not even load the page.
'use strict';

const ports = new Set();
let source = null;
let status = null;  // the last 'open' or 'error', for tabs that join

function post(message) {
  for (const port of ports) port.postMessage(message);
}

function connect() {
  source = new EventSource('/events');
  source.onopen = () => {
    status = {kind: 'open'};
    post(status);
  };
  source.onerror = () => {
    status = {kind: 'error'};
    post(status);
    // EventSource retries a lost connection by itself, but not an answer that is no
    // stream (503 when the server has too many pages): start again later.
    if (source.readyState === EventSource.CLOSED) setTimeout(connect, 2000);
  };
  source.onmessage = (m) => post({kind: 'data', data: m.data});
}

onconnect = (e) => {
  const port = e.ports[0];
  ports.add(port);
  port.onmessage = (m) => {
    if (m.data === 'close') ports.delete(port);
  };
  port.start();
  if (!source) {
    connect();
  } else {
    // The stream's snapshot went by: this tab starts from /api/state.
    port.postMessage({kind: 'joined'});
    if (status) port.postMessage(status);
  }
};
