-- Drives `rtsl lsp` from headless Neovim (0.7 or later) as a real client;
-- run by cli/tests/nvim.rs:
--
--   RTSL_BIN=rtsl RTSL_FILE=flame.rtsl RTSL_OUT=out.json \
--     nvim --headless --clean -n -i NONE -u NONE -c 'luafile client.lua'
--
-- Every step goes through Neovim's own LSP client: it sends didOpen, the
-- incremental didChange that its change tracking computes from buffer edits,
-- and shutdown/exit. What happened is written to RTSL_OUT as JSON for the
-- Rust side to check; a failure is written as {"error": ..., "partial": ...}.

local bin = assert(os.getenv('RTSL_BIN'), 'RTSL_BIN not set')
local file = assert(os.getenv('RTSL_FILE'), 'RTSL_FILE not set')
local out = assert(os.getenv('RTSL_OUT'), 'RTSL_OUT not set')
local TIMEOUT = 20000

local res = {}
-- Every publishDiagnostics for our file, in arrival order.
local published = {}

local function write(t)
  local f = assert(io.open(out, 'w'))
  f:write(vim.fn.json_encode(t))
  f:close()
end

local function main()
  local v = vim.version()
  res.nvim = string.format('%d.%d.%d', v.major, v.minor, v.patch)
  vim.lsp.set_log_level('debug')
  res.log = vim.lsp.get_log_path()

  vim.cmd('edit ' .. vim.fn.fnameescape(file))
  local buf = vim.api.nvim_get_current_buf()
  local uri = vim.uri_from_bufnr(buf)
  res.uri = uri

  local function ours(u)
    return u == uri or vim.uri_to_fname(u) == vim.api.nvim_buf_get_name(buf)
  end

  local exit
  local id = vim.lsp.start_client({
    name = 'rtsl',
    cmd = { bin, 'lsp' },
    root_dir = vim.fn.fnamemodify(file, ':p:h'),
    handlers = {
      ['textDocument/publishDiagnostics'] = function(_, result)
        if result and ours(result.uri) then
          table.insert(published, { version = result.version, diagnostics = result.diagnostics or {} })
        end
      end,
    },
    on_exit = function(code, signal)
      exit = { code = code, signal = signal }
    end,
  })
  assert(id, 'vim.lsp.start_client failed')
  assert(vim.lsp.buf_attach_client(buf, id), 'vim.lsp.buf_attach_client failed')
  local client = vim.lsp.get_client_by_id(id)

  -- Waits for the next publishDiagnostics (after the `seen`-th) that `pred`
  -- accepts; returns its diagnostics.
  local function next_diagnostics(what, seen, pred)
    local found
    local ok = vim.wait(TIMEOUT, function()
      for i = seen + 1, #published do
        if pred(published[i].diagnostics) then
          found = published[i]
          return true
        end
      end
      return false
    end, 10)
    assert(ok, 'timed out waiting for ' .. what .. '; published so far: ' .. vim.fn.json_encode(published))
    return found
  end
  local function empty(d)
    return #d == 0
  end
  local function undefined(d)
    for _, x in ipairs(d) do
      if x.code == 'name-undefined' then
        return true
      end
    end
    return false
  end

  local function request(method, params)
    local r, err = client.request_sync(method, params, 5000, buf)
    assert(r, method .. ': no response (' .. tostring(err) .. ')')
    assert(not r.err, method .. ': ' .. vim.fn.json_encode(r.err or {}))
    return r.result
  end
  local function tokens()
    local r = request('textDocument/semanticTokens/full', { textDocument = { uri = uri } })
    return r and r.data or {}
  end

  -- The line (0-based) and byte column of `needle`'s first occurrence.
  local function locate(needle)
    for i, line in ipairs(vim.api.nvim_buf_get_lines(buf, 0, -1, false)) do
      local c = line:find(needle, 1, true)
      if c then
        return i - 1, c - 1
      end
    end
    error('not in the buffer: ' .. needle)
  end

  -- (a) didOpen: flame is clean.
  local d0 = next_diagnostics('the initial diagnostics', 0, function()
    return true
  end)
  res.initial = d0.diagnostics
  res.initial_version = d0.version
  local caps = client.server_capabilities or client.resolved_capabilities or {}
  local stp = caps.semanticTokensProvider or {}
  res.legend = stp.legend
  res.tokens_initial = tokens()

  -- (b) An edit inside a line: `edgedensity` misspelt where edgecolor uses it
  -- (Neovim sends the smallest change: `it` replaced by `ti`).
  local row, col = locate('FlameColor * edgedensity;')
  local original = vim.api.nvim_buf_get_lines(buf, row, row + 1, false)[1]
  col = col + #'FlameColor * '
  res.edit_line = row
  local seen = #published
  vim.api.nvim_buf_set_text(buf, row, col, row, col + #'edgedensity', { 'edgedenstiy' })
  res.edited_line_text = vim.api.nvim_buf_get_lines(buf, row, row + 1, false)[1]
  local d1 = next_diagnostics('name-undefined after the edit', seen, undefined)
  res.edited = d1.diagnostics
  res.edited_version = d1.version
  res.edited_buf_version = vim.lsp.util.buf_versions[buf]

  -- (c) Hover on a fragment-rate local.
  local hrow, hcol = locate('turbscale*turb')
  res.hover_at = { line = hrow, character = hcol }
  local h = request('textDocument/hover', {
    textDocument = { uri = uri },
    position = { line = hrow, character = hcol },
  })
  local contents = h and h.contents
  res.hover = type(contents) == 'table' and (contents.value or vim.fn.json_encode(contents)) or contents

  -- (d) Semantic tokens, fetched by hand: 0.7 has no semantic-token client.
  res.tokens_edited = tokens()

  -- (e) Undo: back to the file as it was, and clean again.
  seen = #published
  vim.cmd('silent undo')
  res.undone_line_text = vim.api.nvim_buf_get_lines(buf, row, row + 1, false)[1]
  local d2 = next_diagnostics('empty diagnostics after undo', seen, empty)
  res.undone = d2.diagnostics
  res.undone_version = d2.version
  res.undone_buf_version = vim.lsp.util.buf_versions[buf]
  res.tokens_undone = tokens()

  -- (f) Whole lines: append a function using an undefined name after the
  -- last line, then delete those lines again.
  local last = vim.api.nvim_buf_line_count(buf)
  seen = #published
  vim.api.nvim_buf_set_lines(buf, last, last, false, { '', 'float appended(float a) {', '    return a + bogus;', '}' })
  res.appended_line = last + 2
  local d3 = next_diagnostics('name-undefined in the appended lines', seen, undefined)
  res.appended = d3.diagnostics
  seen = #published
  vim.api.nvim_buf_set_lines(buf, last, -1, false, {})
  local d4 = next_diagnostics('empty diagnostics after deleting the appended lines', seen, empty)
  res.deleted = d4.diagnostics
  res.tokens_deleted = tokens()

  -- (g) UTF-16 columns: two edits in quick succession (one didChange with
  -- two changes, or two didChanges), a comment with an astral character
  -- before the name and the misspelling after it; then the line restored.
  local mark = '/*' .. vim.fn.nr2char(0x1D535) .. vim.fn.nr2char(0xE9) .. '*/ '
  local fc = select(2, locate('FlameColor * edgedensity;'))
  seen = #published
  vim.api.nvim_buf_set_text(buf, row, fc, row, fc, { mark })
  local name = fc + #mark + #'FlameColor * '
  vim.api.nvim_buf_set_text(buf, row, name, row, name + #'edgedensity', { 'edgedenstiy' })
  res.utf16_line_text = vim.api.nvim_buf_get_lines(buf, row, row + 1, false)[1]
  res.utf16 = next_diagnostics('name-undefined after the UTF-16 edits', seen, undefined).diagnostics
  -- Hover where Neovim puts the cursor: its own UTF-16 conversion.
  vim.api.nvim_win_set_cursor(0, { row + 1, fc + #mark })
  local hp = vim.lsp.util.make_position_params()
  res.utf16_hover_at = hp.position
  local h2 = request('textDocument/hover', hp)
  res.utf16_hover = h2 and h2.contents and h2.contents.value
  res.utf16_hover_range = h2 and h2.range
  seen = #published
  vim.api.nvim_buf_set_lines(buf, row, row + 1, false, { original })
  res.restored = next_diagnostics('empty diagnostics after restoring the line', seen, empty).diagnostics
  res.tokens_restored = tokens()

  -- Shutdown and exit through the client.
  client.stop()
  res.stopped = vim.wait(TIMEOUT, function()
    return exit ~= nil
  end, 10)
  res.exit = exit
end

local ok, err = xpcall(main, debug.traceback)
if ok then
  write(res)
else
  write({ error = tostring(err), partial = res })
end
vim.cmd('qa!')
